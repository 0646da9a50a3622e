"""The ROM trap's wall time: `run_trap_rom` on the default scenario's Table 5 trap (the case `tailhook
bench rom` times against the full-order model), after one untimed call that compiles it.

    .venv/bin/python tools/rom_trap_time.py [--runs N] [--sets K] [--json]

Per set of N calls: the median of the whole call and of its compiled loop (the trap's `wall_s`) [ms];
then the least of the K sets' medians (the machine's speed drifts by several per cent between runs).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from hil.config import load_config
from hil.roms import load_rom
from hil.scenario.arrest import handover_at_threshold
from hil.scenario.rom_trap import run_trap_rom


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--sets", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cfg = load_config()
    rom = load_rom(None, cfg)
    handover = handover_at_threshold(cfg)
    run_trap_rom(cfg, handover, rom.model)
    sets = []
    for _ in range(args.sets):
        call, loop = [], []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            res = run_trap_rom(cfg, handover, rom.model)
            call.append(1e3 * (time.perf_counter() - t0))
            loop.append(1e3 * res.summary["wall_s"])
        sets.append({"call_ms_median": statistics.median(call), "loop_ms_median": statistics.median(loop),
                     "call_ms_min": min(call)})
    out = {"runs": args.runs, "sets": sets, "call_ms": min(s["call_ms_median"] for s in sets),
           "loop_ms": min(s["loop_ms_median"] for s in sets), "frames": int(res.summary["frames"])}
    if args.json:
        print(json.dumps(out))
        return
    for s in sets:
        print(f"call median {s['call_ms_median']:.2f} ms (least {s['call_ms_min']:.2f}), "
              f"its loop {s['loop_ms_median']:.2f} ms")
    print(f"least median: call {out['call_ms']:.2f} ms, loop {out['loop_ms']:.2f} ms")


if __name__ == "__main__":
    main()
