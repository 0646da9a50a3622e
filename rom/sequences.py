"""Training sequences for the ground-load ROMs from a dataset: per ROM (features.ROMS), each run's
interface features (inputs) and the full-order model's outputs at the dataset's sample rate.

Which runs feed which ROM: a landing feeds all three (its right main gear mirrored into the main
gear ROM); a gear component run its gear's ROM; an arresting-gear component run the arrest ROM.
The arrest ROM also gets every run mirrored about the centreline.
Hook-alone runs (a prescribed pull on the throat, no wire) feed none of them.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit
from scipy.spatial.transform import Rotation

from .dataset import DatasetError, load_manifest, read_run, run_file
from .features import (ARREST_DIAGNOSTICS, ARREST_MIRROR_INPUTS, ARREST_MIRROR_ORDER, ARREST_MIRROR_OUTPUTS,
                       GEAR_DIAGNOSTICS, GEARS, INPUTS, MIRROR_OUTPUTS, OUTPUTS, ROMS, arrest_features, euler_angles,
                       gear_features)

RUN_KINDS_OF = {"nose": ("landing", "nose_gear"), "main": ("landing", "main_gear"), "arrest": ("landing", "arresting_gear")}


@dataclass(frozen=True)
class Geometry:
    """What the features need besides the airframe's state: body-frame reference points [m], the
    wires' places along the landing axis [m] and the engine's configured weight setting [kg]."""
    gear_points_b: dict          # GEARS -> (3,) extended tire contact point
    pivot_b: tuple               # hook pivot
    throat_b: tuple              # hook throat at the deployed angle
    wires_x_m: tuple
    sheave_half_span_m: float    # deck sheaves this far either side of the centreline
    weight_setting_kg: float

    def to_meta(self) -> dict:
        return {"gear_points_b": {g: [float(c) for c in p] for g, p in self.gear_points_b.items()},
                "pivot_b": [float(c) for c in self.pivot_b], "throat_b": [float(c) for c in self.throat_b],
                "wires_x_m": [float(x) for x in self.wires_x_m], "sheave_half_span_m": float(self.sheave_half_span_m),
                "weight_setting_kg": float(self.weight_setting_kg)}

    @staticmethod
    def from_meta(m: dict) -> "Geometry":
        """From an artifact's meta; ValueError naming the field unless every point is 3 finite
        numbers, the wires a list of them and the two scalars finite numbers."""
        def point(v, where, n=3):
            a = np.asarray(v, dtype=float) if isinstance(v, list) and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) else None
            if a is None or a.shape != ((n,) if n is not None else (max(1, a.size),)) or not np.all(np.isfinite(a)):
                raise ValueError(f"{where}: expected {n or 'a non-empty list of'} finite numbers")
            return tuple(float(x) for x in a)

        def number(v, where):
            return point([v], where, 1)[0]
        return Geometry({g: point(m["gear_points_b"][g], f"gear_points_b.{g}") for g in GEARS},
                        point(m["pivot_b"], "pivot_b"), point(m["throat_b"], "throat_b"),
                        point(m["wires_x_m"], "wires_x_m", None), number(m["sheave_half_span_m"], "sheave_half_span_m"),
                        number(m["weight_setting_kg"], "weight_setting_kg"))


@dataclass(frozen=True)
class Sequence:
    rom: str
    run_id: str
    t_s: np.ndarray              # (T,)
    inputs: np.ndarray           # (T, len(INPUTS[rom]))
    outputs: np.ndarray          # (T, len(OUTPUTS[rom]))


@njit(cache=True)
def _gear_rows(x, rmats, point_b, yaw0, mirror, out):
    for k in range(x.shape[0]):
        gear_features(x[k], rmats[k], point_b, yaw0, mirror, out[k])


@njit(cache=True)
def _arrest_rows(x, rmats, pivot_b, throat_b, yaw0, x_wire, half_span, setting, out):
    for k in range(x.shape[0]):
        arrest_features(x[k], rmats[k], pivot_b, throat_b, yaw0, x_wire[k], half_span, setting, out[k])


def _columns(arrays: dict, name: str, wanted) -> np.ndarray:
    cols = arrays[name + ":columns"]
    missing = [c for c in wanted if c not in cols]
    if missing:
        raise DatasetError(f"dataset array {name} lacks columns {missing}")
    return arrays[name][:, [cols.index(c) for c in wanted]]


def _body_wrench(w_frame: np.ndarray, rmats: np.ndarray) -> np.ndarray:
    out = np.empty_like(w_frame)
    out[:, :3] = np.einsum("kji,kj->ki", rmats, w_frame[:, :3])
    out[:, 3:] = np.einsum("kji,kj->ki", rmats, w_frame[:, 3:])
    return out


def run_sequences(run: dict, geometry: Geometry) -> list[Sequence]:
    """The sequences one run (rom.dataset.read_run) gives, for every ROM it feeds."""
    arr, kind, rid = run["arrays"], run["attrs"]["kind"], run["attrs"]["run_id"]
    x = np.ascontiguousarray(arr["airframe/state"], dtype=float)
    q = x[:, 6:10]
    rmats = np.ascontiguousarray(Rotation.from_quat(np.column_stack([q[:, 1:], q[:, :1]])).as_matrix())
    yaw0 = float(euler_angles(rmats[0])[2])
    t = arr["t_s"]
    diag = arr["diagnostics:columns"]
    out: list[Sequence] = []
    gears = {"landing": GEARS, "nose_gear": ("nose",), "main_gear": ("main_left",)}.get(kind, ())
    for g in gears:
        rom = "nose" if g == "nose" else "main"
        mirror = g == "main_right"
        feats = np.empty((x.shape[0], len(INPUTS[rom])))
        _gear_rows(x, rmats, np.asarray(geometry.gear_points_b[g], float), yaw0, mirror, feats)
        y = np.column_stack([_body_wrench(arr[f"interface/{g}/wrench"], rmats),
                             _columns(arr, "diagnostics", [f"{g}_{d}" for d in GEAR_DIAGNOSTICS])])
        if mirror:
            y = y * MIRROR_OUTPUTS
        out.append(Sequence(rom, f"{rid}:{g}", t, feats, y))
    if kind in ("landing", "arresting_gear"):
        wire = _columns(arr, "diagnostics", ["wire"])[:, 0].astype(int)
        wires = np.asarray(geometry.wires_x_m, float)
        x_wire = np.where(wire > 0, wires[np.clip(wire - 1, 0, wires.size - 1)], np.nan)
        c = run["conditions"]
        setting = (c["mass_kg"] + c["weight_setting_error_kg"]) if kind == "landing" else geometry.weight_setting_kg
        feats = np.empty((x.shape[0], len(INPUTS["arrest"])))
        _arrest_rows(x, rmats, np.asarray(geometry.pivot_b, float), np.asarray(geometry.throat_b, float), yaw0, x_wire,
                     geometry.sheave_half_span_m, float(setting), feats)
        y = np.column_stack([_body_wrench(arr["interface/hook/wrench"], rmats),
                             _columns(arr, "diagnostics", list(ARREST_DIAGNOSTICS))])
        out.append(Sequence("arrest", rid, t, feats, y))
        # The same run mirrored (y -> -y): the arrest ROM sees both sides of the centreline.
        out.append(Sequence("arrest", f"{rid}:mirror", t, feats * ARREST_MIRROR_INPUTS,
                            (y * ARREST_MIRROR_OUTPUTS)[:, ARREST_MIRROR_ORDER]))
    for s in out:
        assert s.outputs.shape[1] == len(OUTPUTS[s.rom])
    return out


@dataclass(frozen=True)
class TrainingSet:
    dataset: str
    dataset_hash: str            # SHA-256 over the done runs' ids and checksums
    model_hash: str              # the full-order model's configuration hash
    sequences: dict              # ROMS -> list[Sequence]
    runs: dict                   # run_id -> (kind, conditions, summary)


def load_training_set(data_dir, geometry: Geometry, progress=None) -> TrainingSet:
    """Every done run of a dataset directory as ROM sequences (checksums verified)."""
    data_dir = Path(data_dir)
    man = load_manifest(data_dir)
    if man is None:
        raise DatasetError(f"{data_dir}: no manifest.json here: not a dataset directory (make one with "
                           "`tailhook datagen SWEEP --out DIR`)")
    done = sorted(r for r, e in man["runs"].items() if e["status"] == "done")
    if not done:
        raise DatasetError(f"{data_dir}: no finished runs")
    seqs: dict = {r: [] for r in ROMS}
    runs, h = {}, hashlib.sha256()
    for k, rid in enumerate(done):
        run = read_run(run_file(data_dir, rid), rid)
        h.update(rid.encode())
        h.update(str(run["attrs"]["checksum"]).encode())
        runs[rid] = (run["attrs"]["kind"], run["conditions"], run["attrs"]["summary"])
        for s in run_sequences(run, geometry):
            seqs[s.rom].append(s)
        if progress is not None:
            progress(k + 1, len(done))
    return TrainingSet(str(data_dir), h.hexdigest(), man["model_hash"], seqs, runs)


def describe(ts: TrainingSet) -> str:
    return json.dumps({r: len(v) for r, v in ts.sequences.items()})
