"""`tailhook train`: ROM artifacts from a training dataset, validated on a held-out one.

The artifact (rom/artifact.py) holds every ground ROM's arrays and, in its meta: the geometry the
features use, the provenance (training dataset and its hash, the full-order model's configuration
hash, the code version, the time), each ROM's training record, the training conditions' ranges
(the conditions envelope) and, with a held-out dataset, the validation metrics measured then.
"""

from __future__ import annotations

import math
import time

import numpy as np

from rom.artifact import Artifact, save_artifact
from rom.dataset import load_manifest
from rom.features import INPUTS, OUTPUTS, ROMS
from rom.pod.arresting_gear import THROAT_FEATURES
from rom.runtime import ground_rom_of
from rom.sequences import Geometry, load_training_set

from .airframe.model import hook_point_body
from .config import Config, ConfigError
from .datagen.execute import code_version
from .datagen.cases import LANDING_KEYS
from .scenario.arrest import arrest_setup
from .validation import public, validate_rom

DEFAULT_EPOCHS = 300
DEFAULT_SEED = 2026
POD_STEP_S = 2.0e-4        # the full-order wire's step for the snapshots (the reduced wire's step)
POD_SNAPSHOT_EVERY = 50    # snapshots at 100 Hz
POD_ENERGY_TOL = 1e-8      # 1 - the energy the modes keep
ECSW_TOL = 1e-3            # the weights' relative residual on the projected forces


def rom_geometry(cfg: Config) -> Geometry:
    """The features' geometry from the configuration."""
    ac, hook = cfg.aircraft, cfg.aircraft["hook"]
    return Geometry({g: tuple(ac["gear"][f"{g}_m"]) for g in ("nose", "main_left", "main_right")},
                    tuple(hook["pivot_m"]), tuple(float(c) for c in hook_point_body(hook)),
                    tuple(cfg.carrier["wires"]["distance_from_ramp_m"]),
                    0.5 * cfg.arresting_gear["pendant"]["sheave_span_m"], cfg.arresting_gear["engine"]["weight_setting_kg"])


def train_artifact(cfg: Config, data_dir, kind: str, out, heldout=None, epochs: int = DEFAULT_EPOCHS,
                   seed: int = DEFAULT_SEED, fullorder_cases: int = 1, workers: int = 1, say=print,
                   progress=None) -> dict:
    """Train the ROMs of `kind` on data_dir, validate on heldout (if given), write the artifact at
    out; returns its meta."""
    if kind not in ("neural", "pod"):
        raise ConfigError(f"--kind {kind}: unknown ROM kind (allowed: neural, pod)")
    geo = rom_geometry(cfg)
    t0 = time.perf_counter()
    ts = load_training_set(data_dir, geo)
    if ts.model_hash != cfg.digest():
        say(f"warning: {data_dir} was made with another full-order model configuration "
            f"({ts.model_hash[:12]}, this one {cfg.digest()[:12]})")
    man = load_manifest(data_dir)
    if kind == "neural":
        say(f"training set: {', '.join(f'{r} {len(ts.sequences[r])} runs' for r in ROMS)} ({time.perf_counter() - t0:.0f} s)")
        from rom.neural.train import train_neural

        comps, records = train_neural(ts, epochs, seed, workers=workers, progress=progress)
        names = {"inputs": {r: list(INPUTS[r]) for r in ROMS}, "outputs": {r: list(OUTPUTS[r]) for r in ROMS}}
    else:
        comps, records = train_pod(cfg, data_dir, say=say, progress=progress)
        names = {"inputs": {"arresting_gear": list(THROAT_FEATURES)}, "outputs": {"arresting_gear": ["throat_force_N"]}}
    meta = {
        "geometry": geo.to_meta(),
        "provenance": {"dataset": str(data_dir), "dataset_hash": ts.dataset_hash, "sweep": man["sweep"]["name"],
                       "model_hash": ts.model_hash, "code_version": code_version(),
                       "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())},
        "training": records,
        **names,
        "conditions_ranges": {k: v for k, v in man["ranges"].get("landing", {}).items() if k in LANDING_KEYS},
        "validation": None,
    }
    if heldout is not None:
        say(f"validating on {heldout} ...")
        rom = ground_rom_of(Artifact(kind, comps, meta, str(out)), arrest_setup(cfg))
        meta["validation"] = validation_record(public(validate_rom(cfg, rom, heldout, fullorder_cases)))
    save_artifact(out, kind, comps, meta)
    return meta


def validation_record(report: dict) -> dict:
    """What an artifact keeps of a validation report (hil.validation.public): the aggregates, the
    landings left out, the speed-up, and each case's errors."""
    rec = {k: report[k] for k in ("dataset", "worst", "median", "excluded", "speed", "speedup_vs_fullorder")}
    rec["cases"] = [{k: c[k] for k in ("run_id", "errors")} for c in report["cases"]]
    return rec


def train_pod(cfg: Config, data_dir, energy_tol: float = POD_ENERGY_TOL, ecsw_tol: float = ECSW_TOL,
              say=print, progress=None) -> tuple[dict, dict]:
    """POD-ECSW of the arresting gear (rom/pod/wire.py) on the throat paths of the dataset's engaged
    arresting-gear runs: the full-order wire along each (snapshots at 100 Hz), the basis and the
    weights. Returns (components, training records) for the artifact."""
    from rom.pod.arresting_gear import pod_components
    from rom.pod.wire import (engaged_paths, path_envelope, run_wire_fullorder, train_wire_rom, wire_model,
                              wire_rom_record)

    setup = arrest_setup(cfg)
    wm = wire_model(setup)
    paths = engaged_paths(data_dir, {"arresting_gear"}, setup.wires_x_m)
    if not paths:
        raise ConfigError(f"{data_dir}: no engaged arresting-gear runs to reduce the arresting gear from")
    t0 = time.perf_counter()
    runs = []
    for k, (_, _, path) in enumerate(paths):
        runs.append(run_wire_fullorder(wm, path, POD_STEP_S, POD_SNAPSHOT_EVERY))
        if progress is not None:
            progress("arresting_gear", k + 1, len(paths))
    t_fom = time.perf_counter() - t0
    say(f"full-order wire along {len(paths)} throat paths: {t_fom:.0f} s")
    rom = train_wire_rom(wm, runs, energy_tol=energy_tol, ecsw_tol=ecsw_tol, progress=say)
    lo, hi = path_envelope([p for _, _, p in paths])
    record = {"runs": len(paths), "snapshots": int(sum(r.u.shape[0] for r in runs)), "energy_tol": energy_tol,
              "captured": rom.captured, "ecsw_tol": ecsw_tol, **wire_rom_record(rom, wm),
              "fullorder_s": t_fom, "seconds": time.perf_counter() - t0}
    return {"arresting_gear": pod_components(rom, lo, hi)}, {"arresting_gear": record}


def conditions_outside(meta: dict, cond: dict) -> list[str]:
    """The landing conditions outside the artifact's training ranges, as readable lines."""
    out = []
    for key, value in cond.items():
        rng = meta.get("conditions_ranges", {}).get(key)
        if rng is not None and value is not None and not (rng[0] <= value <= rng[1]):
            out.append(f"{key} = {value:.3g} outside the training range [{rng[0]:.3g}, {rng[1]:.3g}]")
    return out


def handover_conditions(cfg: Config, handover) -> dict:
    """The handover's landing conditions in the sweep's terms (what the conditions envelope checks)."""
    p = handover.pose
    r = p.attitude
    hook = p.position + r @ np.asarray(hook_point_body(cfg.aircraft["hook"]))
    return {"mass_kg": cfg.aircraft["mass"]["mass_kg"], "engaging_speed_mps": float(p.velocity[0]),
            "sink_rate_mps": float(p.velocity[2]), "off_centre_m": float(hook[1]),
            "roll_deg": math.degrees(math.atan2(r[2, 1], r[2, 2])),
            "pitch_deg": -math.degrees(math.asin(max(-1.0, min(1.0, r[2, 0])))),
            "weight_setting_error_kg": cfg.arresting_gear["engine"]["weight_setting_kg"] - cfg.aircraft["mass"]["mass_kg"]}
