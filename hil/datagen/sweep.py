"""Sweep files: which runs a training dataset holds.

A sweep (TOML) has `schema = "tailhook.sweep/1"`, a `name`, a `seed`, a `[settings]` table
(time_limit_s, sample_interval_s, snapshot_interval_s, touchdown_lead_m), and blocks of runs:
- `[landings]`: coupled landings over the conditions of cases.LANDING_KEYS;
- `[components.<kind>]` for kind in nose_gear, main_gear, hook, arresting_gear: component runs on
  prescribed paths over paths.PATH_KEYS (+ `wire`; the hook also paths.THROAT_KEYS).
Each block gives `design` ("lhs": a Latin hypercube of `runs` points with the sweep's seed; "grid":
every combination of `levels` values per key; "list": the explicit `cases`) and `ranges`, one
[lo, hi] per condition (lo = hi holds it fixed). A `[components.ranges]` table is shared by every
component kind, and a kind's own `ranges` override it key by key.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import qmc

from ..config import ConfigError, _read_toml, resolve_shipped
from ..config.schema import Field, validate
from .cases import COMPONENT_PARTS, INTEGER_KEYS, LANDING_KEYS
from .paths import PATH_KEYS, THROAT_KEYS

SWEEP_SCHEMA = "tailhook.sweep/1"
SHIPPED_DIR = Path(__file__).parent / "sweeps"
SHIPPED = ("small", "train", "heldout")
DESIGNS = ("lhs", "grid", "list")

# Allowed range of each condition (inclusive).
LIMITS = {
    "mass_kg": (1000.0, 100000.0), "engaging_speed_mps": (20.0, 120.0), "off_centre_m": (-20.0, 20.0),
    "sink_rate_mps": (0.1, 15.0), "roll_deg": (-30.0, 30.0), "yaw_deg": (-30.0, 30.0), "pitch_deg": (-10.0, 30.0),
    "wire": (1, 8), "weight_setting_error_kg": (-20000.0, 20000.0), "deck_seed": (0, 2**31 - 1),
    "speed_mps": (1.0, 120.0), "runout_start_s": (0.0, 10.0), "runout_m": (5.0, 200.0), "runout_shape": (0.5, 10.0),
    "clearance_m": (0.0, 5.0), "compression_m": (0.01, 2.0), "heave_amp_m": (0.0, 1.0),
    "heave_period_s": (0.05, 10.0), "wobble_deg": (0.0, 15.0), "drift_mps": (-10.0, 10.0), "path_seed": (0, 2**31 - 1),
    "throat_force_kN": (0.0, 2000.0), "throat_force_on_s": (0.0, 10.0), "throat_force_rise_s": (0.01, 5.0),
    "throat_force_elevation_deg": (-45.0, 90.0), "throat_force_azimuth_deg": (-90.0, 90.0),
}
SETTINGS = {
    "time_limit_s": Field("float", 1e-3, 60.0),
    "sample_interval_s": Field("float", 1e-4, 1.0),
    "snapshot_interval_s": Field("float", 1e-4, 10.0),
    "touchdown_lead_m": Field("float", 0.0, 50.0),
}


def condition_keys(kind: str) -> tuple:
    if kind == "landing":
        return LANDING_KEYS
    extra = THROAT_KEYS if kind == "hook" else ()
    return (*PATH_KEYS, "wire", *extra)


@dataclass(frozen=True)
class Sweep:
    name: str
    seed: int
    settings: dict
    ranges: dict        # kind -> {key: (lo, hi)}
    cases: tuple        # ({"run_id", "kind", "conditions"}, ...)
    digest: str         # SHA-256 of the parsed sweep: a dataset belongs to one sweep

    def to_dict(self) -> dict:
        return {"name": self.name, "seed": self.seed, "settings": self.settings, "digest": self.digest,
                "ranges": {k: {c: list(v) for c, v in r.items()} for k, r in self.ranges.items()}}


def resolve_sweep_path(spec: str) -> Path:
    """A sweep file path, or the name of a shipped sweep."""
    return resolve_shipped(spec, SHIPPED, SHIPPED_DIR, "sweep")


def _error(src: str, key: str, msg: str) -> ConfigError:
    return ConfigError(f"sweep {src}: key {key!r}: {msg}")


def _ranges(raw, kind: str, src: str, where: str, base: dict | None = None) -> dict:
    keys = condition_keys(kind)
    raw = dict(base or {}, **(raw or {}))
    if not isinstance(raw, dict):
        raise _error(src, where, "must be a table of [lo, hi] pairs")
    schema = {k: Field("floats", float(LIMITS[k][0]), float(LIMITS[k][1]), length=2) for k in keys}
    unknown = set(raw) - set(keys)
    if unknown:
        raise _error(src, f"{where}.{sorted(unknown)[0]}", f"unknown condition for {kind} runs; allowed: {', '.join(keys)}")
    clean = validate(raw, schema, f"sweep {src} [{where}]")
    out = {}
    for k in keys:
        lo, hi = clean[k]
        if lo > hi:
            raise _error(src, f"{where}.{k}", f"[{lo:g}, {hi:g}] has lo > hi; give [lo, hi] with lo <= hi "
                                              f"within [{LIMITS[k][0]:g}, {LIMITS[k][1]:g}]")
        if k in INTEGER_KEYS and (lo != int(lo) or hi != int(hi)):
            raise _error(src, f"{where}.{k}", "takes whole numbers")
        out[k] = (lo, hi)
    return out


def _design(block: dict, ranges: dict, rng: np.random.Generator, src: str, where: str) -> list[dict]:
    design = block.get("design", "lhs")
    if design not in DESIGNS:
        raise _error(src, f"{where}.design", f"{design!r} is not a design; allowed: {', '.join(DESIGNS)}")
    keys = list(ranges)
    if design == "list":
        cases = block.get("cases")
        if not isinstance(cases, list) or not cases:
            raise _error(src, f"{where}.cases", "the list design needs [[cases]] tables, each giving every condition")
        out = []
        for n, case in enumerate(cases):
            missing = set(keys) - set(case)
            extra = set(case) - set(keys)
            if missing or extra:
                raise _error(src, f"{where}.cases[{n}]", f"missing {sorted(missing)}, unknown {sorted(extra)}; "
                                                          f"each case gives exactly: {', '.join(keys)}")
            for k in keys:
                v = case[k]
                lo, hi = LIMITS[k]
                if not isinstance(v, (int, float)) or isinstance(v, bool) or not lo <= v <= hi:
                    raise _error(src, f"{where}.cases[{n}].{k}", f"{v!r}: give a number in [{lo:g}, {hi:g}]")
            out.append({k: (int(case[k]) if k in INTEGER_KEYS else float(case[k])) for k in keys})
        return out
    if design == "grid":
        levels = block.get("levels", {})
        if not isinstance(levels, dict) or set(levels) - set(keys):
            raise _error(src, f"{where}.levels", f"a table of level counts for keys among {', '.join(keys)}")
        axes = []
        for k in keys:
            lo, hi = ranges[k]
            n = levels.get(k, 1 if lo == hi else 2)
            if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 100:
                raise _error(src, f"{where}.levels.{k}", f"{n!r}: give a whole number of levels in [1, 100]")
            vals = np.linspace(lo, hi, n)
            axes.append(sorted({int(round(v)) for v in vals}) if k in INTEGER_KEYS else [float(v) for v in vals])
        return [dict(zip(keys, combo)) for combo in itertools.product(*axes)]
    runs = block.get("runs")
    if not isinstance(runs, int) or isinstance(runs, bool) or not 1 <= runs <= 100000:
        raise _error(src, f"{where}.runs", f"{runs!r}: the lhs design needs a whole number of runs in [1, 100000]")
    unit = qmc.LatinHypercube(d=len(keys), seed=rng).random(runs)
    out = []
    for row in unit:
        case = {}
        for k, u in zip(keys, row):
            lo, hi = ranges[k]
            if k in INTEGER_KEYS:
                case[k] = int(min(hi, math.floor(lo + u * (hi - lo + 1))))
            else:
                case[k] = float(lo + u * (hi - lo))
        out.append(case)
    return out


def load_sweep(spec: str) -> Sweep:
    """Parse and check a sweep file (or a shipped sweep's name) into its cases."""
    path = resolve_sweep_path(spec)
    src = str(path if spec not in SHIPPED else spec)
    raw = _read_toml(path)
    allowed = {"schema", "name", "seed", "settings", "landings", "components"}
    unknown = set(raw) - allowed
    if unknown:
        raise _error(src, sorted(unknown)[0], f"unknown key; allowed: {', '.join(sorted(allowed))}")
    if raw.get("schema") != SWEEP_SCHEMA:
        raise _error(src, "schema", f"{raw.get('schema')!r}: a sweep file starts with schema = {SWEEP_SCHEMA!r}")
    name, seed = raw.get("name"), raw.get("seed")
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise _error(src, "name", f"{name!r}: give a name of letters, digits, '-' and '_'")
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**63:
        raise _error(src, "seed", f"{seed!r}: give a whole number >= 0")
    settings = validate(raw.get("settings", {}), SETTINGS, f"sweep {src} [settings]")
    blocks = []
    if "landings" in raw:
        blocks.append(("landing", raw["landings"], "landings", None))
    comps = raw.get("components", {})
    if not isinstance(comps, dict):
        raise _error(src, "components", "must be a table of component kinds")
    shared_raw = comps.get("ranges")
    for kind, block in comps.items():
        if kind == "ranges":
            continue
        if kind not in COMPONENT_PARTS:
            raise _error(src, f"components.{kind}", f"unknown component kind; allowed: {', '.join(COMPONENT_PARTS)}")
        shared = {k: v for k, v in (shared_raw or {}).items() if k in condition_keys(kind)}
        blocks.append((kind, block, f"components.{kind}", shared))
    if not blocks:
        raise _error(src, "landings", "a sweep needs [landings] or [components.<kind>] runs")
    seqs = np.random.SeedSequence(seed).spawn(len(blocks))
    ranges, cases = {}, []
    for (kind, block, where, shared), ss in zip(blocks, seqs):
        if not isinstance(block, dict):
            raise _error(src, where, "must be a table")
        extra = set(block) - {"design", "runs", "ranges", "levels", "cases"}
        if extra:
            raise _error(src, f"{where}.{sorted(extra)[0]}", "unknown key; allowed: design, runs, ranges, levels, cases")
        if block.get("design", "lhs") == "list":
            r = {k: (float(LIMITS[k][0]), float(LIMITS[k][1])) for k in condition_keys(kind)}
            if "ranges" in block or shared:
                r = _ranges(block.get("ranges"), kind, src, f"{where}.ranges", shared)
        else:
            r = _ranges(block.get("ranges"), kind, src, f"{where}.ranges", shared)
        ranges[kind] = r
        for n, cond in enumerate(_design(block, r, np.random.default_rng(ss), src, where)):
            cases.append({"run_id": f"{kind}-{n:04d}", "kind": kind, "conditions": cond})
    body = json.dumps({"name": name, "seed": seed, "settings": settings, "cases": cases}, sort_keys=True)
    return Sweep(name, seed, settings, ranges, tuple(cases), hashlib.sha256(body.encode()).hexdigest())
