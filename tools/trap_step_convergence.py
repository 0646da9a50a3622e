"""Step-size convergence of the full-order trap (Table 5 case): peak hook load and stopping distance
at the configured Newmark step and at half of it.

    .venv/bin/python tools/trap_step_convergence.py [--json]
"""

from __future__ import annotations

import argparse
import json
import sys

from hil.config import load_config
from hil.scenario.arrest import handover_at_threshold, run_trap


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    cfg = load_config()
    dt = cfg.scenario["arrest"]["dt_s"]
    rows = []
    for k, step in enumerate((dt, 0.5 * dt)):
        c = cfg.with_value("scenario", "arrest.dt_s", step)
        s = run_trap(c, handover_at_threshold(c)).summary
        rows.append({"dt_s": step, "peak_hook_load_kN": s["peak_hook_load_kN"],
                     "stopping_distance_m": s["stopping_distance_m"], "wall_s": s["wall_s"]})
        print(f"\r{k + 1}/2 steps", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    change = {q: abs(rows[1][q] / rows[0][q] - 1.0) for q in ("peak_hook_load_kN", "stopping_distance_m")}
    out = {"runs": rows, "relative_change": change}
    print(json.dumps(out) if args.json else "\n".join(
        [f"dt {r['dt_s'] * 1e3:.2f} ms: peak hook load {r['peak_hook_load_kN']:.2f} kN, stopping distance "
         f"{r['stopping_distance_m']:.3f} m ({r['wall_s']:.0f} s)" for r in rows]
        + [f"change on halving: load {100 * change['peak_hook_load_kN']:.2f} %, distance "
           f"{100 * change['stopping_distance_m']:.2f} %"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
