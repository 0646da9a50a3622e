"""Runout of the arresting engine over engaging speeds (constant-runout check): a point mass of the
configured aircraft mass caught centred by one wire's gear, weight setting as configured.

    .venv/bin/python tools/constant_runout.py [--speeds 50 55 60 65 70] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys

from fullorder.components.arresting_gear import point_mass_runout
from hil.config import load_config


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--speeds", type=float, nargs="+", default=[50.0, 55.0, 60.0, 65.0, 70.0], metavar="MPS")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    cfg = load_config()
    mass = cfg.aircraft["mass"]["mass_kg"]
    runouts = {}
    for k, v in enumerate(args.speeds):
        runouts[v] = point_mass_runout(cfg.arresting_gear, v, mass)
        print(f"\r{k + 1}/{len(args.speeds)} speeds", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    spread = max(runouts.values()) / min(runouts.values()) - 1.0
    out = {"mass_kg": mass, "runout_m": runouts, "spread": spread}
    print(json.dumps(out) if args.json else "\n".join(
        [f"{v:5.1f} m/s: runout {r:.2f} m" for v, r in runouts.items()] + [f"spread {100 * spread:.1f} %"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
