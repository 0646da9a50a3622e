"""The lumped arresting gear (rom/lumped/arresting_gear.py) open loop on a dataset's landings: each
landing's full-order throat path drives the lumped gear of the wire it caught; its hook load is
compared with the full-order one (10 Hz low-passed peak, as loads reports quote it, and the RMS
difference from engagement to stop over the full-order peak, as `tailhook validate` does), its
crosshead payout at the stop with the full-order crosshead's, and the impulse of the pull's lateral
(frame y) part over the capture's first CAPTURE_S and in LATERAL_WINDOWS_S after the catch (what
turns an off-centre aircraft: toward the near sheave first, then back toward the centreline), with
the sum over the landings of the two models' differences per window.

    python tools/lumped_arrest_study.py DATA [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fullorder.arrest import ACCEL_CUTOFF_HZ, lowpass  # noqa: E402
from hil.config import load_config  # noqa: E402
from hil.datagen.cases import landing_config  # noqa: E402
from rom.dataset import DatasetError, load_manifest, read_run, run_file  # noqa: E402
from rom.lumped.arresting_gear import lumped_arrest_run, lumped_arresting_gear, new_lumped_state  # noqa: E402

CAPTURE_S = 0.2  # s from the engagement
LATERAL_WINDOWS_S = ((0.0, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 0.7))  # s from the engagement


def lateral_impulse_kNs(t, fy_N, t0, lo, hi) -> float:
    """The impulse [kN s] of a lateral force fy_N [N] sampled at t [s] from t0 + lo to t0 + hi [s]."""
    w = (t >= t0 + lo) & (t <= t0 + hi)
    return float(np.trapezoid(fy_N[w], t[w]) / 1e3)


def study_case(cfg, run: dict) -> dict:
    arr, fom = run["arrays"], run["attrs"]["summary"]
    wire_x = cfg.carrier["wires"]["distance_from_ramp_m"][fom["wire"] - 1]
    model = lumped_arresting_gear(cfg.arresting_gear, cfg.hook["contact"]["cable_friction"])
    st = new_lumped_state(model)
    t = arr["t_s"]
    throat = np.ascontiguousarray(arr["interface/arresting_gear/throat"])
    ref_force = arr["interface/arresting_gear/throat_force"]
    ref = np.linalg.norm(ref_force, axis=1)
    payout_ref = arr["diagnostics"][:, arr["diagnostics:columns"].index("payout_m")]
    forces, payout = np.zeros((t.size, 3)), np.zeros(t.size)
    dts = np.diff(t, prepend=t[0])
    lumped_arrest_run(model, new_lumped_state(model), wire_x, throat, dts, forces, payout)  # compiles on the first case
    wall = time.perf_counter()
    lumped_arrest_run(model, st, wire_x, throat, dts, forces, payout)
    wall = time.perf_counter() - wall
    hook = np.linalg.norm(forces, axis=1)
    dt = float(np.median(np.diff(t)))
    t0 = fom["t_engage_s"]
    t1 = fom["t_stop_s"] if fom["t_stop_s"] is not None else t[-1]
    after, window = t >= t0, (t >= t0) & (t <= t1)
    peak_ref = lowpass(ref, dt, ACCEL_CUTOFF_HZ)[after].max()
    peak = lowpass(hook, dt, ACCEL_CUTOFF_HZ)[after].max()
    return {"wire": fom["wire"],
            "peak_hook_load_10hz_kN": float(peak / 1e3), "fullorder_peak_hook_load_10hz_kN": float(peak_ref / 1e3),
            "peak_hook_load_10hz_err": float(peak / peak_ref - 1.0),
            "hook_load_nrmse": float(np.sqrt(np.mean((hook[window] - ref[window]) ** 2)) / ref[window].max()),
            "payout_at_stop_err_m": float(payout[window][-1] - payout_ref[window][-1]),
            "capture_lateral_impulse_kNs": lateral_impulse_kNs(t, forces[:, 1], t0, 0.0, CAPTURE_S),
            "fullorder_capture_lateral_impulse_kNs": lateral_impulse_kNs(t, ref_force[:, 1], t0, 0.0, CAPTURE_S),
            "lateral_impulse_windows_kNs": [[lateral_impulse_kNs(t, f[:, 1], t0, lo, hi) for lo, hi in LATERAL_WINDOWS_S]
                                            for f in (forces, ref_force)],
            "frame_us": float(wall / (t.size - 1) * 1e6), "frame_s": dt}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", metavar="DATA", help="dataset directory (tailhook datagen)")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    args = ap.parse_args(argv)
    data = Path(args.data)
    man = load_manifest(data)
    if man is None:
        raise DatasetError(f"{data}: no manifest.json here: not a dataset directory")
    cfg0 = load_config()
    lead = man["sweep"]["settings"]["touchdown_lead_m"]
    cases = []
    for rid in sorted(r for r, e in man["runs"].items() if e["status"] == "done" and e["kind"] == "landing"):
        run = read_run(run_file(data, rid), rid)
        if not run["attrs"]["summary"]["engaged"]:
            continue
        case = study_case(landing_config(cfg0, run["conditions"], lead), run)
        case["run_id"] = rid
        cases.append(case)
        if not args.json:
            print(f"{rid}: wire {case['wire']}, 10 Hz peak {case['peak_hook_load_10hz_kN']:.0f} kN against "
                  f"{case['fullorder_peak_hook_load_10hz_kN']:.0f} ({100 * case['peak_hook_load_10hz_err']:+.1f} %), "
                  f"NRMSE {100 * case['hook_load_nrmse']:.1f} %, payout at the stop {case['payout_at_stop_err_m']:+.2f} m, "
                  f"lateral impulse of the capture {case['capture_lateral_impulse_kNs']:+.2f} kN s against "
                  f"{case['fullorder_capture_lateral_impulse_kNs']:+.2f} (by window: " +
                  ", ".join(f"{a:+.2f}/{b:+.2f}" for a, b in zip(*case["lateral_impulse_windows_kNs"])) +
                  f"); {case['frame_us']:.2f} us a {1e3 * case['frame_s']:g} ms frame")
    summary = {k: {"median": statistics.median(abs(c[k]) for c in cases), "worst": max(abs(c[k]) for c in cases)}
               for k in ("peak_hook_load_10hz_err", "hook_load_nrmse", "payout_at_stop_err_m", "frame_us")}
    summary["lateral_impulse_gap_kNs"] = [sum(abs(c["lateral_impulse_windows_kNs"][0][k] - c["lateral_impulse_windows_kNs"][1][k])
                                              for c in cases) for k in range(len(LATERAL_WINDOWS_S))]
    if args.json:
        print(json.dumps({"dataset": str(data), "cases": cases, "summary": summary}))
    else:
        for k, v in summary.items():
            if k != "lateral_impulse_gap_kNs":
                print(f"{k}: median {v['median']:.3f}, worst {v['worst']:.3f} (absolute)")
        print("lateral impulse, lumped less full-order, summed over the landings in each window: " +
              ", ".join(f"{lo:g}-{hi:g} s {g:.2f} kN s" for (lo, hi), g in zip(LATERAL_WINDOWS_S, summary["lateral_impulse_gap_kNs"])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
