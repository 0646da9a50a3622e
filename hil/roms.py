"""The ROM backend's artifacts: the shipped default, loading with the configuration check, and
`tailhook bench rom`."""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rom.artifact import Artifact, ArtifactError
from rom.handle import new_handle
from rom.runtime import (FRAME_S, GroundRom, NeuralLandingGears, ground_frames, handle_frame, load_ground_rom,
                         new_ground_state)

from .config import Config

WARM_UP_S = 1.0  # s of the full-order trap run untimed before the timed one
DEFAULT_ROM = Path(__file__).resolve().parent / "config" / "data" / "ground_rom.h5"


@dataclass(frozen=True)
class LoadedRom:
    model: GroundRom
    artifact: Artifact
    path: str
    model_hash_match: bool    # trained on this configuration's full-order model

    def describe(self) -> dict:
        pod = self.artifact.kind == "pod"
        return {"kind": self.artifact.kind, "artifact": self.path, "model_hash_match": self.model_hash_match,
                "trained_on": self.artifact.meta["provenance"]["dataset"],
                "components": {"gears": "neural" if isinstance(self.model.landing_gears, NeuralLandingGears) else "lumped full-order",
                               "arresting gear": "POD-ECSW" if pod else "lumped full-order",
                               "hook": "lumped full-order", "hook stress": "full-order beams, lumped loads"}}


def _meta_errors(meta: dict) -> list[str]:
    """What the runtime and its reports read from an artifact's meta, checked (geometry: by
    rom.sequences.Geometry.from_meta)."""
    errors = []
    prov = meta.get("provenance")
    if not isinstance(prov, dict) or not all(isinstance(prov.get(k), str) for k in ("model_hash", "dataset")):
        errors.append("'provenance' must hold the texts 'model_hash' and 'dataset'")
    ranges = meta.get("conditions_ranges", {})
    if not isinstance(ranges, dict) or not all(
            isinstance(r, list) and len(r) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        for v in r) for r in ranges.values()):
        errors.append("'conditions_ranges' must map each condition to [low, high] numbers")
    for key in ("training", "inputs", "outputs"):
        if not isinstance(meta.get(key, {}), dict):
            errors.append(f"{key!r} must be a table")
    if not isinstance(meta.get("validation"), (dict, type(None))):
        errors.append("'validation' must be a table or null")
    return errors


def load_rom(path, cfg: Config, neural_gears: bool = False) -> LoadedRom:
    """The artifact at path (None: the shipped default) as a runtime model; neural_gears: its gear
    nets instead of the lumped gears."""
    from .scenario.arrest import arrest_setup
    from .scenario.rom_trap import lumped_build_error

    p = DEFAULT_ROM if path is None else Path(path)
    try:
        model, art = load_ground_rom(p, arrest_setup(cfg), neural_gears)
    except ArtifactError:
        raise
    except ValueError as exc:  # geometry or parameters the full-order builders reject
        raise lumped_build_error(exc) from None
    errors = _meta_errors(art.meta)
    if errors:
        raise ArtifactError(f"{p}: meta: {'; '.join(errors)}")
    return LoadedRom(model, art, str(p), art.meta["provenance"]["model_hash"] == cfg.digest())


def recorded_frames(cfg: Config, rom: LoadedRom):
    """A ROM trap of the `--scenario arrest` case (compiling and warming up the frame), logged at
    every frame, and its airframe states as frame inputs: (handover, ts (n,) [s], xs (n, 13)
    rom/features layout, rs (n, 3, 3) body -> frame). Every frame, not the log's usual interval: fed
    a state every 2 ms as 1 ms frames, the gears saw the airframe move twice as far as its velocity
    says, and the nose gear's axle blew up every 40 frames or so (and restarted)."""
    from fullorder.arrest import COL
    from scipy.spatial.transform import Rotation

    from .scenario.arrest import handover_at_threshold
    from .scenario.rom_trap import run_trap_rom

    handover = handover_at_threshold(cfg)
    log = run_trap_rom(cfg.with_value("scenario", "arrest.log_interval_s", FRAME_S), handover, rom.model).log
    xs = np.ascontiguousarray(np.column_stack([log[:, COL["x_m"]:COL["x_m"] + 6], log[:, COL["quat_w"]:COL["quat_w"] + 4],
                                               log[:, COL["p_rps"]:COL["p_rps"] + 3]]))
    q = xs[:, 6:10]
    rs = np.ascontiguousarray(Rotation.from_quat(np.column_stack([q[:, 1:], q[:, :1]])).as_matrix())
    return handover, log[:, COL["t_s"]].copy(), xs, rs


def warm_up_fullorder(cfg: Config, handover) -> None:
    """The full-order trap's first WARM_UP_S, untimed: its kernels compile on first use (minutes on
    a cold cache), so that a timed run after it measures the stepping alone."""
    from .scenario.arrest import run_trap

    run_trap(cfg.with_value("scenario", "arrest.time_limit_s", WARM_UP_S), handover, partitioned=True)


def bench_rom(cfg: Config, rom: LoadedRom, repeats: int = 3) -> dict:
    """One frame of every ground ROM: per-frame wall time called from Python on a handle (what a
    Python loop pays) and in a compiled loop; and the whole `--scenario arrest` trap with the full-order model
    (partitioned) against the ROM, same machine, same run."""
    from .scenario.arrest import run_trap
    from .scenario.rom_trap import ROM_FRAME_S, run_trap_rom

    handover, ts, xs, rs = recorded_frames(cfg, rom)
    setting = cfg.arresting_gear["engine"]["weight_setting_kg"]
    yaw0 = float(np.arctan2(rs[0, 1, 0], rs[0, 0, 0]))
    per_frame = []
    for _ in range(repeats):
        h = new_handle(rom.model, new_ground_state(rom.model, yaw0, setting))
        for k in range(ts.size):
            t0 = time.perf_counter_ns()
            handle_frame(h, ts[k], xs[k], rs[k])
            per_frame.append(time.perf_counter_ns() - t0)
    wrenches = np.zeros((ts.size, 6))
    compiled = []
    for _ in range(repeats):
        st = new_ground_state(rom.model, yaw0, setting)
        t0 = time.perf_counter_ns()
        ground_frames(rom.model, st, ts, xs, rs, wrenches)
        compiled.append((time.perf_counter_ns() - t0) / ts.size)
    us = np.array(per_frame) / 1e3
    warm_up_fullorder(cfg, handover)
    t0 = time.perf_counter()
    run_trap(cfg, handover, partitioned=True)
    fom_wall = time.perf_counter() - t0
    rom_walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_trap_rom(cfg, handover, rom.model)
        rom_walls.append(time.perf_counter() - t0)
    rom_wall = statistics.median(rom_walls)
    return {"benchmark": "rom", "kind": rom.artifact.kind, "components": rom.describe()["components"],
            "artifact": rom.path, "frame_s": ROM_FRAME_S,
            "frames": int(ts.size), "frame_us_median": float(np.median(us)), "frame_us_p99": float(np.percentile(us, 99)),
            "frame_us_compiled": float(statistics.median(compiled)) / 1e3, "case": "scenario arrest",
            "fullorder_wall_s": fom_wall, "rom_wall_s": rom_wall, "speedup_vs_fullorder": fom_wall / rom_wall}
