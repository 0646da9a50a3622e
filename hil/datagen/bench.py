"""`tailhook bench datagen`: sweep throughput with 1 and 2 local workers, measured side by side."""

from __future__ import annotations

import dataclasses
import tempfile
import time

from rom.dataset import dataset_bytes

from ..config import Config
from .execute import run_sweep
from .sweep import load_sweep


def bench_datagen(cfg: Config, run_s: float = 0.3) -> dict:
    """The small sweep with runs of run_s simulated seconds, into fresh directories, with 1 then 2
    workers. Returns runs per hour for each, their ratio and bytes per run."""
    sweep = load_sweep("small")
    sweep = dataclasses.replace(sweep, settings=dict(sweep.settings, time_limit_s=run_s),
                                digest=f"{sweep.digest}-bench-{run_s}")
    rows, size = [], 0
    for workers in (1, 2):
        with tempfile.TemporaryDirectory(prefix="tailhook-bench-") as tmp:
            t0 = time.perf_counter()
            man = run_sweep(sweep, cfg, tmp, workers=workers, progress=True)
            wall = time.perf_counter() - t0
            done = sum(r["status"] == "done" for r in man["runs"].values())
            size = dataset_bytes(tmp)
        rows.append({"workers": workers, "wall_s": wall, "runs_done": done, "runs_per_hour": done / wall * 3600.0})
    return {"benchmark": "datagen", "runs": len(sweep.cases), "run_sim_s": run_s, "workers": rows,
            "runs_per_hour_1": rows[0]["runs_per_hour"], "runs_per_hour_2": rows[1]["runs_per_hour"],
            "scaling_2_vs_1": rows[1]["runs_per_hour"] / rows[0]["runs_per_hour"],
            "bytes_per_run": size / max(1, rows[1]["runs_done"])}
