"""`tailhook bench campaign`: landings per minute of the default campaign's first landings, run as
`tailhook campaign` runs them (worker processes started, the ROM loaded in each, chunks written),
in a temporary directory."""

from __future__ import annotations

import statistics
import tempfile
import time

from ..config import Config
from .execute import read_table, run_campaign
from .spec import load_campaign


def bench_campaign(cfg: Config, landings: int = 200, workers: int = 2) -> dict:
    campaign = load_campaign("default", cfg)
    sub = campaign.first(min(landings, campaign.landings))
    with tempfile.TemporaryDirectory(prefix="tailhook-bench-campaign-") as tmp:
        t0 = time.perf_counter()
        table_path, _ = run_campaign(sub, cfg, tmp, workers=workers, progress=False)
        wall = time.perf_counter() - t0
        res = read_table(table_path)["results"]
    return {"benchmark": "campaign", "landings": sub.landings, "workers": workers, "wall_s": wall,
            "landings_per_min": 60.0 * sub.landings / wall,
            "simulated_s_per_wall_s": float(res["sim_s"].sum()) / wall,
            "landing_wall_s_median": statistics.median(res["wall_s"].tolist())}
