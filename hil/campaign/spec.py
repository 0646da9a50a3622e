"""Campaign files: the landing conditions' distributions and how many landings to draw.

A campaign (TOML) has `schema = "tailhook.campaign/1"`, a `name`, a `seed`, `landings` (how many),
a `[settings]` table (SETTINGS), a `[conditions]` table and optionally `[controllers.<name>]` tables.
Each condition (CONDITIONS; one not given is held at the configuration's value) is a number (held
fixed) or a distribution table:
- `{ dist = "normal", mean, std }`, `{ dist = "uniform", low, high }`,
- `{ dist = "truncated_normal", mean, std, low, high }`,
- `{ dist = "empirical", values = [...], weights = [...] }`: the values with these weights (default
  equal), drawn as they are (a discrete table),
- `{ dist = "table", x = [...], cdf = [...] }`: a continuous empirical distribution, its CDF
  piecewise linear through the points (x increasing, cdf rising from 0 to 1).
`controller` takes `empirical` over the names of the `[controllers]` tables; each such table gives
dotted control.toml keys and their values (`"guidance.path_gains" = { kp = 0.2, ki = 0.04, kd = 0.3 }`),
an empty table the shipped law. Every draw must lie in the condition's allowed range (LIMITS).
Each condition draws from its own random stream (the campaign's seed and the condition's name), so
adding a condition leaves the others' draws alone; each landing also gets an environment seed (the
air wake's and the deck motion's random streams).
"""

from __future__ import annotations

import hashlib
import json
import zlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy import stats

from ..config import Config, ConfigError, _read_toml, resolve_shipped
from ..config.schema import Field, validate

CAMPAIGN_SCHEMA = "tailhook.campaign/1"
SHIPPED_DIR = Path(__file__).parent / "campaigns"
SHIPPED = ("default", "small")
DEFAULT_CONTROLLER = "reference"  # the shipped control law, when a campaign names no controllers

# Numeric conditions: allowed range (inclusive) and what each is.
LIMITS = {
    "airspeed_error_mps": (-15.0, 15.0),        # at the gate, against the approach airspeed for the mass
    "glide_slope_error_m": (-20.0, 20.0),       # at the gate: the hook above the beam
    "lineup_error_m": (-30.0, 30.0),            # at the gate: the hook to starboard of the centreline
    "wod_speed_mps": (0.0, 30.0),               # wind over deck
    "wod_angle_deg": (-30.0, 30.0),             # its direction from the bow, + to starboard
    "mass_kg": (5000.0, 30000.0),
    "cg_shift_m": (-0.5, 0.5),                  # centre of gravity moved forward (body x)
    "weight_setting_error_kg": (-5000.0, 5000.0),  # the engine's weight setting minus the mass
}
CONDITIONS = (*LIMITS, "controller")
DISTS = {"normal": ("mean", "std"), "uniform": ("low", "high"), "truncated_normal": ("mean", "std", "low", "high"),
         "empirical": ("values", "weights"), "table": ("x", "cdf")}
OPTIONAL = {"weights"}
SETTINGS = {
    "gate_range_m": Field("float", 200.0, 5000.0),          # the gate: horizontal distance from the aim point
    "confirm_worst": Field("int", 0, 100),                  # full-order re-runs of the N worst landings
    "confirm_tolerance": Field("float", 0.0, 1.0),          # the ROM's validated error of the 10 Hz peak hook load
    "chunk_landings": Field("int", 1, 1000),                # landings per task (a worker's unit, a resume's grain)
}
LANDINGS_MAX = 1_000_000


@dataclass(frozen=True)
class Campaign:
    name: str
    seed: int
    landings: int
    settings: dict
    conditions: dict     # name -> the parsed distribution (or a number)
    controllers: dict    # name -> {dotted control.toml key: value}
    draws: dict          # name -> (landings,) array: the drawn conditions (controller: indices into names)
    environment_seeds: np.ndarray  # (landings,) int64
    digest: str          # SHA-256 of the parsed campaign: a results directory belongs to one campaign

    @property
    def controller_names(self) -> tuple:
        return tuple(self.controllers)

    def landing(self, i: int) -> dict:
        """Landing i's conditions: the drawn ones, its controller's name and its environment seed."""
        cond = {k: float(v[i]) for k, v in self.draws.items() if k != "controller"}
        cond["controller"] = self.controller_names[int(self.draws["controller"][i])]
        cond["environment_seed"] = int(self.environment_seeds[i])
        return cond

    def first(self, n: int) -> "Campaign":
        """The campaign's first n landings as a campaign of their own (the same draws)."""
        return replace(self, landings=n, draws={k: v[:n] for k, v in self.draws.items()},
                       environment_seeds=self.environment_seeds[:n],
                       digest=hashlib.sha256(f"{self.digest}:first:{n}".encode()).hexdigest())

    def to_dict(self) -> dict:
        return {"name": self.name, "seed": self.seed, "landings": self.landings, "settings": self.settings,
                "conditions": self.conditions, "controllers": self.controllers, "digest": self.digest}


def resolve_campaign_path(spec: str) -> Path:
    """A campaign file path, or the name of a shipped campaign."""
    return resolve_shipped(spec, SHIPPED, SHIPPED_DIR, "campaign")


def _error(src: str, key: str, msg: str) -> ConfigError:
    return ConfigError(f"campaign {src}: key {key!r}: {msg}")


def _numbers(v, src, where, what) -> np.ndarray:
    if (not isinstance(v, list) or not v
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise _error(src, where, f"{v!r}: give {what}, a non-empty list of numbers")
    a = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(a)):
        raise _error(src, where, f"{v!r}: every number must be finite")
    return a


def _number(v, src, where) -> float:
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v):
        raise _error(src, where, f"{v!r}: give a finite number")
    return float(v)


def _parse_dist(name: str, raw, src: str, controllers: tuple) -> dict | float:
    """One condition's specification, checked; a fixed value is returned as a number."""
    where = f"conditions.{name}"
    if name != "controller" and not isinstance(raw, dict):
        value = _number(raw, src, where)
        lo, hi = LIMITS[name]
        if not lo <= value <= hi:
            raise _error(src, where, f"{value:g} outside the allowed range [{lo:g}, {hi:g}]")
        return value
    if name == "controller" and isinstance(raw, str):
        raw = {"dist": "empirical", "values": [raw]}
    if not isinstance(raw, dict):
        raise _error(src, where, f"{raw!r}: give a number or a table {{dist = ..., ...}}")
    dist = raw.get("dist")
    if not isinstance(dist, str) or dist not in DISTS:
        raise _error(src, f"{where}.dist", f"{dist!r} is not a distribution; allowed: {', '.join(DISTS)}")
    if name == "controller" and dist != "empirical":
        raise _error(src, f"{where}.dist", "the controller is drawn from an empirical table of controller names")
    params = DISTS[dist]
    extra = set(raw) - {"dist", *params}
    missing = set(params) - set(raw) - OPTIONAL
    if extra or missing:
        raise _error(src, where, f"a {dist} distribution takes {', '.join(params)}"
                     + (f"; unknown {sorted(extra)}" if extra else "") + (f"; missing {sorted(missing)}" if missing else ""))
    out = {"dist": dist}
    if dist == "empirical":
        values = raw["values"]
        if name == "controller":
            if not isinstance(values, list) or not values or not all(isinstance(v, str) for v in values):
                raise _error(src, f"{where}.values", f"{values!r}: give a non-empty list of controller names")
            unknown = [v for v in values if v not in controllers]
            if unknown:
                raise _error(src, f"{where}.values", f"{unknown[0]!r} is not a controller; the campaign's "
                             f"[controllers] tables: {', '.join(controllers)}")
            out["values"] = list(values)
        else:
            out["values"] = [float(v) for v in _numbers(values, src, f"{where}.values", "the values")]
        n = len(out["values"])
        weights = raw.get("weights")
        w = np.ones(n) if weights is None else _numbers(weights, src, f"{where}.weights", "a weight per value")
        if w.size != n or np.any(w < 0) or w.sum() <= 0:
            raise _error(src, f"{where}.weights", f"{weights!r}: give {n} weights >= 0, not all zero")
        out["weights"] = [float(x) for x in w / w.sum()]
    elif dist == "table":
        x = _numbers(raw["x"], src, f"{where}.x", "the values")
        cdf = _numbers(raw["cdf"], src, f"{where}.cdf", "the CDF at each value")
        if x.size < 2 or x.size != cdf.size:
            raise _error(src, where, "a table gives x and cdf of the same length, at least 2 points")
        if np.any(np.diff(x) <= 0):
            raise _error(src, f"{where}.x", f"{raw['x']!r}: the values must be strictly increasing")
        if np.any(np.diff(cdf) < 0) or cdf[0] != 0.0 or cdf[-1] != 1.0:
            raise _error(src, f"{where}.cdf", f"{raw['cdf']!r}: the CDF must rise from 0 to 1, never falling")
        out.update(x=[float(v) for v in x], cdf=[float(v) for v in cdf])
    else:
        for p in params:
            out[p] = _number(raw[p], src, f"{where}.{p}")
        if "std" in out and out["std"] <= 0:
            raise _error(src, f"{where}.std", f"{out['std']:g}: the standard deviation must be > 0")
        if "low" in out and out["low"] >= out["high"]:
            raise _error(src, where, f"low {out['low']:g} >= high {out['high']:g}: give low < high")
    if name != "controller":
        lo, hi = LIMITS[name]
        support = {"uniform": ("low", "high"), "truncated_normal": ("low", "high")}.get(dist)
        bounds = ((out[support[0]], out[support[1]]) if support else
                  (min(out["values"]), max(out["values"])) if dist == "empirical" else
                  (out["x"][0], out["x"][-1]) if dist == "table" else None)
        if bounds is not None and not (lo <= bounds[0] and bounds[1] <= hi):
            raise _error(src, where, f"its values [{bounds[0]:g}, {bounds[1]:g}] leave the allowed range "
                                     f"[{lo:g}, {hi:g}]")
    return out


def _stream(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(name.encode())]))


def draw(name: str, spec, n: int, seed: int, src: str = "") -> np.ndarray:
    """n draws of one condition (spec: _parse_dist's result) from its own stream."""
    rng = _stream(seed, name)
    if not isinstance(spec, dict):
        return np.full(n, float(spec))
    d = spec["dist"]
    if d == "empirical":
        idx = rng.choice(len(spec["values"]), size=n, p=spec["weights"])
        return idx.astype(np.int64) if name == "controller" else np.asarray(spec["values"], float)[idx]
    if d == "table":
        return np.interp(rng.random(n), spec["cdf"], spec["x"])
    if d == "uniform":
        return stats.uniform(spec["low"], spec["high"] - spec["low"]).rvs(n, random_state=rng)
    if d == "normal":
        out = stats.norm(spec["mean"], spec["std"]).rvs(n, random_state=rng)
    else:
        a, b = (spec["low"] - spec["mean"]) / spec["std"], (spec["high"] - spec["mean"]) / spec["std"]
        return np.clip(stats.truncnorm(a, b, spec["mean"], spec["std"]).rvs(n, random_state=rng),
                       spec["low"], spec["high"])
    lo, hi = LIMITS[name]
    bad = np.flatnonzero((out < lo) | (out > hi))
    if bad.size:
        raise _error(src, f"conditions.{name}", f"landing {bad[0]} draws {out[bad[0]]:.4g}, outside the allowed range "
                     f"[{lo:g}, {hi:g}] ({bad.size} of {n} draws); give a truncated_normal with low and high inside it")
    return out


def _controllers(raw, src: str, cfg: Config | None) -> dict:
    if raw is None:
        return {DEFAULT_CONTROLLER: {}}
    if not isinstance(raw, dict) or not raw or not all(isinstance(v, dict) for v in raw.values()):
        raise _error(src, "controllers", "give [controllers.<name>] tables of dotted control.toml keys")
    out = {}
    for name, overrides in raw.items():
        if cfg is not None:
            for key, value in overrides.items():
                try:
                    cfg.with_value("control", key, value)
                except ConfigError as exc:
                    raise _error(src, f"controllers.{name}.{key}", str(exc)) from None
        out[name] = dict(overrides)
    return out


def load_campaign(spec: str, cfg: Config | None = None) -> Campaign:
    """Parse and check a campaign file (or a shipped campaign's name) and draw its landings; with
    cfg, every controller's overrides are checked against the control configuration."""
    path = resolve_campaign_path(spec)
    src = spec if spec in SHIPPED else str(path)
    raw = _read_toml(path)
    allowed = {"schema", "name", "seed", "landings", "settings", "conditions", "controllers"}
    unknown = set(raw) - allowed
    if unknown:
        raise _error(src, sorted(unknown)[0], f"unknown key; allowed: {', '.join(sorted(allowed))}")
    if raw.get("schema") != CAMPAIGN_SCHEMA:
        raise _error(src, "schema", f"{raw.get('schema')!r}: a campaign file starts with schema = {CAMPAIGN_SCHEMA!r}")
    name, seed, landings = raw.get("name"), raw.get("seed"), raw.get("landings")
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise _error(src, "name", f"{name!r}: give a name of letters, digits, '-' and '_'")
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**63:
        raise _error(src, "seed", f"{seed!r}: give a whole number >= 0")
    if not isinstance(landings, int) or isinstance(landings, bool) or not 1 <= landings <= LANDINGS_MAX:
        raise _error(src, "landings", f"{landings!r}: give a whole number of landings in [1, {LANDINGS_MAX}]")
    settings = validate(raw.get("settings", {}), SETTINGS, f"campaign {src} [settings]")
    controllers = _controllers(raw.get("controllers"), src, cfg)
    cond_raw = raw.get("conditions", {})
    if not isinstance(cond_raw, dict):
        raise _error(src, "conditions", "must be a table of conditions")
    extra = set(cond_raw) - set(CONDITIONS)
    if extra:
        raise _error(src, f"conditions.{sorted(extra)[0]}", f"unknown condition; allowed: {', '.join(CONDITIONS)}")
    conditions = {k: _parse_dist(k, v, src, tuple(controllers)) for k, v in cond_raw.items()}
    if "controller" not in conditions:
        if len(controllers) > 1:
            raise _error(src, "conditions.controller", "the campaign has several [controllers]: say how they are "
                         "drawn (controller = { dist = \"empirical\", values = [...], weights = [...] })")
        conditions["controller"] = {"dist": "empirical", "values": list(controllers), "weights": [1.0]}
    draws = {k: draw(k, v, landings, seed, src) for k, v in conditions.items()}
    env = _stream(seed, "environment_seed").integers(0, 2**31 - 1, size=landings, dtype=np.int64)
    body = json.dumps({"name": name, "seed": seed, "landings": landings, "settings": settings,
                       "conditions": conditions, "controllers": controllers}, sort_keys=True)
    return Campaign(name, seed, landings, settings, conditions, controllers, draws, env,
                    hashlib.sha256(body.encode()).hexdigest())
