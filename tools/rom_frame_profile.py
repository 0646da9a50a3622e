"""Where a frame of the lumped ground ROMs goes: each part timed in a compiled loop over the airframe
states of the `--scenario arrest` ROM trap (the inputs `tailhook bench rom` uses), side by side in one
run: the whole frame, the gears (and their strut and tire kernel calls alone), the arrest's features,
the hook (and with its stress) and the arresting gear.

    .venv/bin/python tools/rom_frame_profile.py [--repeats N] [--json]

Per part: the median and the minimum over the repeats of the time per frame [us].
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
from numba import njit

from fullorder.elements.strut import strut_force
from fullorder.elements.tire import tire_force
from hil.config import load_config
from hil.roms import load_rom, recorded_frames
from rom.features import arrest_features
from rom.lumped.arresting_gear import lumped_arrest_step, lumped_engage
from rom.lumped.hook import hook_throat, lumped_hook_step, lumped_hook_stress_Pa
from rom.lumped.landing_gear import lumped_gears_step
from rom.runtime import FRAME_S, ground_frame, new_ground_state


@njit(cache=True, error_model="numpy")
def _frame(m, st, ts, xs, rs):
    for k in range(ts.shape[0]):
        ground_frame(m, st, ts[k], xs[k], rs[k])


@njit(cache=True, error_model="numpy")
def _gears(m, st, ts, xs, rs):
    for k in range(ts.shape[0]):
        lumped_gears_step(m.landing_gears, st.gears, xs[k], rs[k], FRAME_S)


@njit(cache=True, error_model="numpy")
def _gear_kernels(m, st, ts, xs, rs):
    """The gears' kernel calls of a frame (4 substeps x 3 gears) on fixed inputs."""
    g = st.gears
    sp, sv, so, tp, tv, to, plane = g.work[0], g.work[1], g.work[2], g.work[3], g.work[4], g.work[5], g.work[6]
    qn, w, q = g.rot[0], g.rot[1], g.rot[2]
    qn[0, 0] = qn[1, 1] = qn[2, 2] = 1.0
    struts, tires = m.landing_gears.struts, m.landing_gears.tires
    n = max(1, int(round(FRAME_S / m.landing_gears.substep_s)))
    for k in range(ts.shape[0]):
        for i in range(n):
            for j in range(3):
                sp[8], tp[2] = 1.0 + 1e-3 * i, 0.2 + 1e-3 * j
                strut_force(struts, j, sp, sv, qn, w, q, so, g.diag[0])
                tire_force(tires, j, plane, tp, tv, to, g.diag[1])


@njit(cache=True, error_model="numpy")
def _arrest_features(m, st, ts, xs, rs):
    for k in range(ts.shape[0]):
        arrest_features(xs[k], rs[k], m.pivot_b, m.throat_b, 0.0, 10.0, m.sheave_half_span_m, 2.0e4, st.x_arrest)


@njit(cache=True, error_model="numpy")
def _hook(m, st, ts, xs, rs):
    for k in range(ts.shape[0]):
        hook_throat(m.hook, st.hook, xs[k], rs[k])
        lumped_hook_step(m.hook, st.hook, xs[k], rs[k], st.hook_force, FRAME_S)


@njit(cache=True, error_model="numpy")
def _hook_and_stress(m, st, ts, xs, rs):
    for k in range(ts.shape[0]):
        hook_throat(m.hook, st.hook, xs[k], rs[k])
        lumped_hook_step(m.hook, st.hook, xs[k], rs[k], st.hook_force, FRAME_S)
        st.diag[0] = lumped_hook_stress_Pa(m.hook, st.hook)


@njit(cache=True, error_model="numpy")
def _arresting_gear(m, st, ts, xs, rs):
    """Engaged at the first state's throat, pulled along the recorded path."""
    for k in range(ts.shape[0]):
        hook_throat(m.hook, st.hook, xs[k], rs[k])
        lumped_arrest_step(m.arresting_gear, st.gear, st.hook.throat[:3], st.hook.throat[3:], FRAME_S, st.hook_force)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cfg = load_config()
    rom = load_rom(None, cfg)
    m = rom.model
    _, ts, xs, rs = recorded_frames(cfg, rom)
    yaw0 = float(np.arctan2(rs[0, 1, 0], rs[0, 0, 0]))
    setting = cfg.arresting_gear["engine"]["weight_setting_kg"]
    parts = {"frame": _frame, "gears": _gears, "gear kernels": _gear_kernels, "arrest features": _arrest_features,
             "hook": _hook, "hook and its stress": _hook_and_stress, "arresting gear": _arresting_gear}
    times = {name: [] for name in parts}
    for r in range(args.repeats + 1):
        for name, fn in parts.items():
            st = new_ground_state(m, yaw0, setting)
            if fn is _arresting_gear:
                hook_throat(m.hook, st.hook, xs[0], rs[0])
                lumped_engage(m.arresting_gear, st.gear, st.hook.throat[0], st.hook.throat)
            t0 = time.perf_counter_ns()
            fn(m, st, ts, xs, rs)
            if r:  # the first round compiles
                times[name].append((time.perf_counter_ns() - t0) / ts.size / 1e3)
    out = {name: {"us_median": statistics.median(v), "us_min": min(v)} for name, v in times.items()}
    if args.json:
        print(json.dumps({"frames": int(ts.size), "parts": out}))
        return
    print(f"{ts.size} frames of the --scenario arrest ROM trap, {args.repeats} repeats; us per frame")
    for name, v in out.items():
        print(f"  {name:22s} median {v['us_median']:6.2f}  min {v['us_min']:6.2f}")


if __name__ == "__main__":
    main()
