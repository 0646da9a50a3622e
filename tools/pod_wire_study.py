"""POD-ECSW of the arresting gear as a component: trained on the throat paths of a training
dataset's runs that engaged, checked on a held-out dataset's landings, against the full-order wire
on the same paths (the hook load at 10 Hz, as the paper quotes it), with step times side by side.

    .venv/bin/python tools/pod_wire_study.py DATA/train DATA/heldout [--energy-tol T] [--ecsw-tol T]
        [--kinds arresting_gear] [--json] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from fullorder.arrest import lowpass
from hil.config import load_config
from hil.scenario.arrest import arrest_setup
from rom.pod.wire import (engaged_paths, run_wire_fullorder, run_wire_rom, train_wire_rom, wire_model,
                          wire_rom_record)

DT_S = 2.0e-4
SNAPSHOT_EVERY = 50   # 100 Hz snapshots for the basis and the weights
CUTOFF_HZ = 10.0


def _progress(what: str, k: int, n: int) -> None:
    print(f"\r{what} {k}/{n}", end="" if k < n else "\n", file=sys.stderr, flush=True)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("train", type=Path)
    p.add_argument("heldout", type=Path)
    p.add_argument("--energy-tol", type=float, default=1e-8)
    p.add_argument("--ecsw-tol", type=float, default=1e-3)
    p.add_argument("--kinds", default="arresting_gear", help="run kinds to train on, comma-separated")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", type=Path)
    args = p.parse_args()
    setup = arrest_setup(load_config())
    wm = wire_model(setup)
    train = engaged_paths(args.train, set(args.kinds.split(",")), setup.wires_x_m)
    heldout = engaged_paths(args.heldout, {"landing"}, setup.wires_x_m)
    if not train or not heldout:
        print("error: no engaged runs to train on or to check", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    runs = []
    for k, (_, _, path) in enumerate(train):
        runs.append(run_wire_fullorder(wm, path, DT_S, SNAPSHOT_EVERY))
        _progress("full-order training runs", k + 1, len(train))
    t_fom = time.perf_counter() - t0
    t0 = time.perf_counter()
    rom = train_wire_rom(wm, runs, energy_tol=args.energy_tol, ecsw_tol=args.ecsw_tol,
                         progress=lambda text: print(text, file=sys.stderr, flush=True))
    t_train = time.perf_counter() - t0
    cases = []
    for k, (name, _, path) in enumerate(heldout):
        t0 = time.perf_counter()
        fo = run_wire_fullorder(wm, path, DT_S)
        t1 = time.perf_counter()
        ro = run_wire_rom(rom, wm, path, DT_S)
        t2 = time.perf_counter()
        f = lowpass(np.linalg.norm(fo.force_N, axis=1), DT_S, CUTOFF_HZ)
        r = lowpass(np.linalg.norm(ro.force_N, axis=1), DT_S, CUTOFF_HZ)
        cases.append({"case": name, "peak_hook_load_10hz_kN": float(f.max() / 1e3),
                      "peak_hook_load_10hz_err": float(abs(r.max() / f.max() - 1.0)),
                      "hook_load_10hz_nrmse": float(np.sqrt(np.mean((r - f) ** 2)) / f.max()),
                      "fullorder_step_us": (t1 - t0) / f.size * 1e6, "rom_step_us": (t2 - t1) / f.size * 1e6,
                      "t_s": fo.t_s, "fullorder": f, "rom": r})
        _progress("held-out landings", k + 1, len(heldout))
    keys = ("peak_hook_load_10hz_err", "hook_load_10hz_nrmse", "fullorder_step_us", "rom_step_us")
    out = {**wire_rom_record(rom, wm), "captured": rom.captured, "train_runs": len(train),
           "snapshots": int(sum(r.u.shape[0] for r in runs)), "fullorder_train_s": t_fom,
           "offline_s": t_train,
           "cases": [{k: v for k, v in c.items() if k not in ("t_s", "fullorder", "rom")} for c in cases],
           "median": {k: float(np.median([c[k] for c in cases])) for k in keys},
           "worst": {k: float(np.max([c[k] for c in cases])) for k in keys}}
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        worst = max(cases, key=lambda c: c["hook_load_10hz_nrmse"])
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(worst["t_s"], worst["fullorder"] / 1e3, label="full-order wire")
        ax.plot(worst["t_s"], worst["rom"] / 1e3, "--", label=f"POD-ECSW, {rom.modes} modes")
        ax.set(xlabel="time since the wire entered the model [s]", ylabel="hook load, 10 Hz [kN]",
               title=f"{worst['case']}: the worst held-out case (throat path prescribed)")
        ax.legend()
        fig.tight_layout()
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.plot, dpi=120)
    print(json.dumps(out, indent=2) if args.json else
          "\n".join(f"{k}: {v}" for k, v in out.items() if k != "cases"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
