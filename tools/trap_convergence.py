"""Convergence of the full-order trap, the reference the ROMs are validated against: the figures
`tailhook validate` compares (peak hook load raw and low-passed at 10 Hz, stopping distance, the
three tire peaks, the hook's stress raw and at 10 Hz) at the configured Newmark step and pendant
element, at half the step, at twice and at half the pendant element, and at half of both. The change
of each figure on refining is an estimate of the reference's own discretisation error, to set beside
a ROM's error.

    .venv/bin/python tools/trap_convergence.py [--landing DATA RUN_ID] [--quarter-element] [--json]

Without --landing: the Table 5 case (`tailhook fly --scenario arrest`); with it, the conditions of a
landing of a dataset made by `tailhook datagen` (its wire, speed, mass, attitude, off-centre).
--quarter-element adds a run at a quarter of the pendant element (about 4 times the half element's
wall time).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hil.config import load_config  # noqa: E402
from hil.datagen.cases import landing_config  # noqa: E402
from hil.scenario.arrest import handover_at_threshold, run_trap  # noqa: E402
from rom.dataset import read_landing  # noqa: E402

FIGURES = ("peak_hook_load_kN", "peak_hook_load_10hz_kN", "stopping_distance_m", "peak_nlg_kN", "peak_mlg_left_kN",
           "peak_mlg_right_kN", "max_hook_stress_MPa", "max_hook_stress_10hz_MPa")


def _case_config(args):
    cfg = load_config()
    if args.landing is None:
        return cfg, "Table 5 case"
    data, rid = Path(args.landing[0]), args.landing[1]
    man, run = read_landing(data, rid)
    settings = man["sweep"]["settings"]
    cond = run["conditions"]
    cfg = landing_config(cfg, cond, settings["touchdown_lead_m"])
    return cfg.with_value("scenario", "arrest.time_limit_s", float(settings["time_limit_s"])), f"{data.name}/{rid}"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--landing", nargs=2, metavar=("DATA", "RUN_ID"), help="a dataset's landing instead of Table 5's case")
    p.add_argument("--quarter-element", action="store_true", help="also a run at a quarter of the pendant element")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    cfg, case = _case_config(args)
    dt = cfg.scenario["arrest"]["dt_s"]
    h = cfg.arresting_gear["pendant"]["fine_element_m"]
    variants = (("configured", dt, h), ("half step", 0.5 * dt, h), ("twice the element", dt, 2.0 * h),
                ("half the element", dt, 0.5 * h), ("half of both", 0.5 * dt, 0.5 * h)) \
        + ((("a quarter of the element", dt, 0.25 * h),) if args.quarter_element else ())
    rows = []
    for k, (name, step, element) in enumerate(variants):
        c = cfg.with_value("scenario", "arrest.dt_s", step).with_value("arresting_gear", "pendant.fine_element_m", element)
        s = run_trap(c, handover_at_threshold(c)).summary
        rows.append({"variant": name, "dt_s": step, "fine_element_m": element, "wire": s["wire"], "dofs": s["dofs"],
                     "wall_s": s["wall_s"], **{q: s[q] for q in FIGURES}})
        print(f"\r{k + 1}/{len(variants)} runs", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    base = rows[0]
    change = {r["variant"]: {q: r[q] / base[q] - 1.0 for q in FIGURES} for r in rows[1:]}
    out = {"case": case, "runs": rows, "relative_change": change}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{case}:")
    for r in rows:
        print(f"  {r['variant']} (dt {r['dt_s'] * 1e3:.2f} ms, pendant element {r['fine_element_m']:.2f} m, "
              f"{r['dofs']} dofs, {r['wall_s']:.0f} s): wire {r['wire']}, " + ", ".join(f"{q} {r[q]:.1f}" for q in FIGURES))
    for name, ch in change.items():
        print(f"  {name} against configured: " + ", ".join(f"{q} {100 * v:+.2f} %" for q, v in ch.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
