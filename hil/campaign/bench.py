"""`tailhook bench campaign`: landings per minute of the default campaign's first landings, run as
`tailhook campaign` runs them (worker processes started, the ROM loaded in each, chunks written),
in a temporary directory; then the first of them that trapped flown again with the full-order trap
in this process (after an untimed warm-up), against the median landing's wall time in the campaign
(a whole landing, gate to stop, as a worker pays it)."""

from __future__ import annotations

import statistics
import tempfile
import time

import numpy as np

from ..config import Config
from .confirm import fullorder_landing
from .execute import read_table, run_campaign
from .landing import OUTCOMES
from .spec import load_campaign


def bench_campaign(cfg: Config, landings: int = 200, workers: int = 2) -> dict:
    campaign = load_campaign("default", cfg)
    sub = campaign.first(min(landings, campaign.landings))
    with tempfile.TemporaryDirectory(prefix="tailhook-bench-campaign-") as tmp:
        t0 = time.perf_counter()
        table_path, _ = run_campaign(sub, cfg, tmp, workers=workers, progress=False)
        wall = time.perf_counter() - t0
        res = read_table(table_path)["results"]
    trapped = np.flatnonzero(res["outcome"] == OUTCOMES.index("trap"))
    fom = None
    if trapped.size:
        i = int(trapped[0])
        fom = fullorder_landing(cfg, sub.landing(i), sub.controllers, sub.settings["gate_range_m"])
    return {"benchmark": "campaign", "landings": sub.landings, "workers": workers, "wall_s": wall,
            "landings_per_min": 60.0 * sub.landings / wall,
            "simulated_s_per_wall_s": float(res["sim_s"].sum()) / wall,
            "landing_wall_s_median": statistics.median(res["wall_s"].tolist()),
            "fullorder_landing": None if fom is None else i,
            "fullorder_trap_wall_s": None if fom is None else fom["wall_s"],
            "speedup_vs_fullorder": None if fom is None else fom["wall_s"] / statistics.median(res["wall_s"].tolist())}
