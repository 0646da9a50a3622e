"""Full-order re-runs of a campaign's worst landings: the same approach from the same gate (a
landing is deterministic), then the trap with the full-order model (monolithic, the reference the
ROM was validated against) from the same handover; its 10 Hz peak hook load against the ROM's.
Each re-run is written as it finishes (confirm/landing-NNNNN.json) and kept on a rerun."""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

from rom.dataset import SUSPECT_ENERGY_ERROR, write_json_atomic

from ..config import Config
from ..roms import WARM_UP_S
from ..scenario.arrest import handover_from_approach, run_trap
from ..scenario.runs import run_approach
from .landing import landing_setup
from .spec import Campaign

_WARM: list = []  # non-empty once this process has run a full-order trap
COMPARED = ("peak_hook_load_10hz_kN", "peak_hook_load_kN", "stopping_distance_m", "peak_nlg_kN", "peak_mlg_left_kN",
            "peak_mlg_right_kN", "max_hook_stress_10hz_MPa")


def fullorder_landing(cfg: Config, cond: dict, controllers: dict, gate_range_m: float) -> dict:
    """Worker side: the landing flown again with the full-order trap; its summary's COMPARED
    figures, outcome, wire, energy balance and wall time (the trap's, after a warm-up in a new process)."""
    cfg, gate = landing_setup(cfg, cond, controllers, gate_range_m)
    approach = run_approach(cfg, gate)
    handover = handover_from_approach(cfg, approach.sim)
    if not _WARM:  # the process's first: its kernels compile (minutes on a cold cache), untimed
        run_trap(cfg.with_value("scenario", "arrest.time_limit_s", WARM_UP_S), handover)
        _WARM.append(True)
    t0 = time.perf_counter()
    s = run_trap(cfg, handover).summary
    return {**{k: s[k] for k in COMPARED}, "outcome": s["outcome"], "wire": s["wire"],
            "energy_balance_error": s["energy_balance_error"], "wall_s": time.perf_counter() - t0}


def confirm_path(out: Path, index: int) -> Path:
    return out / "confirm" / f"landing-{index:05d}.json"


def confirm_worst(campaign: Campaign, cfg: Config, out, worst: list, tolerance: float, workers: int = 1,
                  progress: bool = True) -> list:
    """Full-order re-runs of the landings `worst` (statistics' "worst" entries); returns one record
    per landing: both models' figures, the 10 Hz peak's error and whether it is within tolerance."""
    out = Path(out)
    (out / "confirm").mkdir(parents=True, exist_ok=True)
    done = {}
    for w in worst:
        try:
            rec = json.loads(confirm_path(out, w["index"]).read_text())
            if rec.get("digest") == campaign.digest:
                done[w["index"]] = rec["fullorder"]
        except (OSError, ValueError, KeyError):
            pass
    todo = [w for w in worst if w["index"] not in done]
    from tqdm import tqdm

    bar = tqdm(total=len(worst), initial=len(done), unit="full-order trap", disable=not progress, file=sys.stderr,
               dynamic_ncols=True, desc="confirm", smoothing=0.0)
    args = (campaign.controllers, campaign.settings["gate_range_m"])

    def record(index: int, fom: dict) -> None:
        write_json_atomic(confirm_path(out, index), {"digest": campaign.digest, "index": index, "fullorder": fom})
        done[index] = fom
        bar.update(1)

    try:
        if workers == 1:
            for w in todo:
                record(w["index"], fullorder_landing(cfg, campaign.landing(w["index"]), *args))
        elif todo:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                pending = {pool.submit(fullorder_landing, cfg, campaign.landing(w["index"]), *args): w["index"]
                           for w in todo}
                while pending:
                    fin, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in fin:
                        record(pending.pop(fut), fut.result())
    finally:
        bar.close()
    records = []
    for w in worst:
        rom, fom = w["results"], done[w["index"]]
        err = abs(rom["peak_hook_load_10hz_kN"] - fom["peak_hook_load_10hz_kN"]) / fom["peak_hook_load_10hz_kN"] \
            if fom["peak_hook_load_10hz_kN"] else None
        suspect = fom["energy_balance_error"] is not None and abs(fom["energy_balance_error"]) > SUSPECT_ENERGY_ERROR
        records.append({"index": w["index"], "conditions": w["conditions"],
                        "rom": {k: rom[k] for k in COMPARED} | {"outcome": rom["outcome"], "wire": rom["wire"]},
                        "fullorder": fom, "peak_hook_load_10hz_err": err,
                        "same_wire": fom["wire"] == rom["wire"], "fullorder_suspect": bool(suspect),
                        "within_tolerance": err is not None and err <= tolerance})
    return records
