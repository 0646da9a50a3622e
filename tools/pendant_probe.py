"""The pendant's two sides at the hook's throat, full-order against lumped, on one landing of a
dataset. The full-order landing is run again with a probe that reads its pendant at every row of
its log, and the lumped arresting gear (rom/lumped/arresting_gear.py) is driven open loop with the
stored run's throat path. Per window after the catch and per side (port, starboard), the full-order
side gives:
  - its mean elastic tension: its bars' stretch over their rest lengths, which the capstan law holds;
  - its mean bar force, the dashpot's part included;
  - the bar force and the rope's lateral (frame y) direction PROBE_M from the throat. Their
    products give back the full-order lateral pull on the throat (the check column);
  - the rope's length beyond its chord, throat to deck sheave;
  - the terminal's offset from that chord.
The lumped side gives its tension, its elastic part, its rope's lateral direction at the throat and
its length beyond the chord. The rerun's hook load is checked against the stored run's.

    python tools/pendant_probe.py DATA RUN_ID [--arresting-gear-file FILE] [--window S] [--until S] [--json]

A landing at 0.5 m takes about a minute, at 0.125 m several.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fullorder.arrest import COL  # noqa: E402
from fullorder.elements.common import node_position  # noqa: E402
from hil.config import load_config  # noqa: E402
from hil.datagen.cases import landing_run, sweep_config  # noqa: E402
from rom.dataset import read_landing  # noqa: E402
from rom.lumped.arresting_gear import (lumped_arrest_step, lumped_arresting_gear, lumped_engage,  # noqa: E402
                                       new_lumped_state)

PROBE_M = 1.0  # how far from the throat a side's tension and direction are read [m]
SIDES = ("port", "starboard")
FOM_KEYS = ("elastic_kN", "bar_mean_kN", "probe_kN", "probe_dir_y", "beyond_chord_m", "terminal_off_m")
LUMPED_KEYS = ("tension_kN", "elastic_kN", "dir_y", "beyond_chord_m")


def fullorder_sides(run, gear: dict) -> np.ndarray | None:
    """The full-order pendant's sides now (an ArrestRun): (2, len(FOM_KEYS)), port then starboard;
    None before the hook and a wire are in the model."""
    bt, st = run.built, run.st
    if bt.wire is None or bt.hook is None:
        return None
    m, w = bt.model, bt.wire
    xt, p = np.zeros(3), np.zeros(3)
    node_position(m, st.u, bt.hook.throat, xt)
    nodes = np.zeros((len(w.pendant), 3))
    for i, n in enumerate(w.pendant):
        node_position(m, st.u, n, p)
        nodes[i] = p
    bars = np.asarray(w.pendant_bars)
    lengths = np.linalg.norm(np.diff(nodes, axis=0), axis=1)
    rest, force = st.bar_rest[bars], st.bar_force[bars]
    k = int(np.argmin(np.linalg.norm(0.5 * (nodes[:-1] + nodes[1:]) - xt, axis=1)))  # the throat's bar
    ea = gear["pendant"]["axial_stiffness_N"]
    out = np.zeros((2, len(FOM_KEYS)))
    for s, (side_bars, near, step, terminal) in enumerate(((np.arange(k), k, -1, 0),
                                                           (np.arange(k + 1, bars.size), k + 1, 1, len(nodes) - 1))):
        j = near
        while 0 < j < len(nodes) - 1 and np.linalg.norm(nodes[j] - xt) < PROBE_M:
            j += step
        direction = (nodes[j] - xt) / np.linalg.norm(nodes[j] - xt)
        probe_bar = j - 1 if step > 0 else j
        sheave = m.sheave_cables.sheave[w.sheave_cables[s]]  # the side's deck sheave
        chord = xt - sheave
        unit = chord / np.linalg.norm(chord)
        to_terminal = nodes[terminal] - sheave
        path = lengths[side_bars].sum() + np.linalg.norm(nodes[near] - xt) + np.linalg.norm(to_terminal)
        out[s] = (ea * (lengths[side_bars].sum() - rest[side_bars].sum()) / rest[side_bars].sum() / 1e3,
                  (force[side_bars] * lengths[side_bars]).sum() / lengths[side_bars].sum() / 1e3,
                  force[probe_bar] / 1e3, direction[1],
                  path - np.linalg.norm(chord),
                  np.linalg.norm(to_terminal - (to_terminal @ unit) * unit))
    return out


def lumped_sides(cfg, run: dict) -> tuple[np.ndarray, np.ndarray]:
    """The lumped gear open loop on the stored run's throat path: t (n,) [s] and (n, 2, len(LUMPED_KEYS))."""
    arr, fom = run["arrays"], run["attrs"]["summary"]
    wire_x = cfg.carrier["wires"]["distance_from_ramp_m"][fom["wire"] - 1]
    m = lumped_arresting_gear(cfg.arresting_gear, cfg.hook["contact"]["cable_friction"])
    st = new_lumped_state(m)
    t, throat = arr["t_s"], np.ascontiguousarray(arr["interface/arresting_gear/throat"])
    force = np.zeros(3)
    out = np.zeros((t.size, 2, len(LUMPED_KEYS)))
    for k in range(1, t.size):
        if math.isnan(st.wire_x[0]) and throat[k, 0] > wire_x:
            lumped_engage(m, st, wire_x, throat[k, :3].copy())
        lumped_arrest_step(m, st, throat[k, :3].copy(), throat[k, 3:].copy(), t[k] - t[k - 1], force)
        w = st.work
        for s in range(2):
            elastic = m.k1 * max(w[s, 0] - st.u[s, 0], 0.0)  # the spring's part at the step's end
            out[k, s] = (st.tension[s] / 1e3, elastic / 1e3, w[s, 3], w[s, 0] - w[s, 8] + st.rest[s])
    return t, out


def probe(data: Path, run_id: str, gear_file: str | None, window_s: float, until_s: float) -> dict:
    man, run = read_landing(data, run_id)
    settings = {**man["sweep"]["settings"], "snapshot_interval_s": None}
    rows: list[tuple[float, np.ndarray]] = []
    cfg0 = sweep_config(load_config(arresting_gear=gear_file) if gear_file else load_config(), settings)
    gear = cfg0.arresting_gear

    def on_log(r):
        sides = fullorder_sides(r, gear)
        if sides is not None:
            rows.append((float(r.st.t[0]), sides))

    cfg, fo = landing_run(cfg0, run["conditions"], settings, on_log=on_log)
    result = fo.run()
    arr, fom = run["arrays"], run["attrs"]["summary"]
    te = fom["t_engage_s"]
    t_fo = np.array([r[0] for r in rows])
    sides_fo = np.array([r[1] for r in rows])
    t_ref, lumped = lumped_sides(cfg, run)
    # The rerun against the stored run: its hook load on the stored run's times.
    log_t, log_load = result.log[:, COL["t_s"]], result.log[:, COL["hook_load_N"]]
    stored = arr["diagnostics"][:, arr["diagnostics:columns"].index("hook_load_N")]
    rerun_err = float(np.max(np.abs(np.interp(t_ref, log_t, log_load) - stored)) / max(stored.max(), 1.0))
    ref_fy = arr["interface/arresting_gear/throat_force"][:, 1]
    windows = []
    for lo in np.arange(0.0, until_s - 1e-9, window_s):
        a = (t_fo >= te + lo) & (t_fo < te + lo + window_s)
        b = (t_ref >= te + lo) & (t_ref < te + lo + window_s)
        if not a.any() or not b.any():
            continue
        f, g = sides_fo[a].mean(axis=0), lumped[b].mean(axis=0)
        pull_fy = float(np.mean((sides_fo[a][:, :, 2] * sides_fo[a][:, :, 3]).sum(axis=1)))  # sum of T dir_y
        windows.append({"from_s": float(lo), "to_s": float(lo + window_s),
                        "fullorder": {side: dict(zip(FOM_KEYS, map(float, f[s]))) for s, side in enumerate(SIDES)},
                        "lumped": {side: dict(zip(LUMPED_KEYS, map(float, g[s]))) for s, side in enumerate(SIDES)},
                        "fullorder_fy_kN": float(ref_fy[b].mean() / 1e3), "probe_fy_kN": pull_fy})
    return {"dataset": str(data), "run_id": run_id, "t_engage_s": te, "rerun_hook_load_err": rerun_err,
            "probe_m": PROBE_M, "windows": windows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", metavar="DATA", help="dataset directory (tailhook datagen)")
    ap.add_argument("run_id", metavar="RUN_ID", help="one of its landings, e.g. landing-0001")
    ap.add_argument("--arresting-gear-file", metavar="FILE", help="the arresting_gear.toml the dataset was made with")
    ap.add_argument("--window", type=float, default=0.025, metavar="S", help="window length [s] (default 0.025)")
    ap.add_argument("--until", type=float, default=0.4, metavar="S", help="last window's end after the catch [s]")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    args = ap.parse_args(argv)
    if not (0.0 < args.window <= args.until):
        ap.error(f"--window must be > 0 and <= --until, not {args.window} and {args.until}")
    out = probe(Path(args.data), args.run_id, args.arresting_gear_file, args.window, args.until)
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{out['run_id']}: caught at {out['t_engage_s']:.3f} s; the rerun's hook load differs from the "
          f"stored run's by {out['rerun_hook_load_err']:.1e} of its peak at most")
    print("window [s] | side | full-order: elastic, bar mean, bar and dir y at 1 m [kN, -], beyond chord, "
          "terminal off [m] | lumped: tension, elastic [kN], dir y, beyond chord [m]")
    for w in out["windows"]:
        for side in SIDES:
            f, g = w["fullorder"][side], w["lumped"][side]
            print(f"{w['from_s']:.3f}-{w['to_s']:.3f} | {side:9s} | {f['elastic_kN']:5.0f} {f['bar_mean_kN']:5.0f} "
                  f"{f['probe_kN']:5.0f} {f['probe_dir_y']:+.3f} {f['beyond_chord_m']:.3f} {f['terminal_off_m']:.3f} | "
                  f"{g['tension_kN']:5.0f} {g['elastic_kN']:5.0f} {g['dir_y']:+.3f} {g['beyond_chord_m']:.3f}")
        print(f"{'':11s} | lateral pull: full-order {w['fullorder_fy_kN']:+.1f} kN, from the probe's sides "
              f"{w['probe_fy_kN']:+.1f} kN")
    return 0


if __name__ == "__main__":
    sys.exit(main())
