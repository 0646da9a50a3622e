"""Configuration: the shipped TOML files, user overrides, and validation on load.

A configuration is eight files -- aircraft, control, carrier, environment, scenario, and the
full-order ground components arresting_gear, landing_gear, hook -- plus the aerodynamic table file
named by the aircraft file. Any command can be pointed at a directory holding
some or all of them (`--config DIR`) or at single files; what is not given comes from the package.
"""

from __future__ import annotations

import copy
import hashlib
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import files
from .schema import ConfigError, validate, without_defaults

DATA_DIR = Path(__file__).parent / "data"
SECTIONS = ("aircraft", "control", "carrier", "environment", "scenario", "arresting_gear", "landing_gear", "hook")
SCHEMAS = {
    "aircraft": files.AIRCRAFT,
    "control": files.CONTROL,
    "carrier": files.CARRIER,
    "environment": files.ENVIRONMENT,
    "scenario": files.SCENARIO,
    "arresting_gear": files.ARRESTING_GEAR,
    "landing_gear": files.LANDING_GEAR,
    "hook": files.HOOK,
}

__all__ = ["Config", "ConfigError", "load_config", "load_hil_settings", "DATA_DIR", "SECTIONS"]


@dataclass(frozen=True)
class Config:
    """Validated configuration. Each section is a nested dict of plain values (SI unless the key says)."""

    aircraft: dict
    control: dict
    carrier: dict
    environment: dict
    scenario: dict
    arresting_gear: dict
    landing_gear: dict
    hook: dict
    aero: dict
    sources: dict  # section name -> Path of the file it came from

    def with_value(self, section: str, dotted_key: str, value: Any) -> "Config":
        """A copy with one value replaced and the section validated again."""
        if section not in SCHEMAS:
            raise ConfigError(f"unknown configuration section {section!r}; allowed: {', '.join(SECTIONS)}")
        data = copy.deepcopy(getattr(self, section))
        node = data
        keys = dotted_key.split(".")
        for k in keys[:-1]:
            if not isinstance(node.get(k), dict):
                raise ConfigError(f"{section}: no table {k!r} in key {dotted_key!r}")
            node = node[k]
        if keys[-1] not in node:
            raise ConfigError(f"{section}: unknown key {dotted_key!r}")
        node[keys[-1]] = value
        clean = validate(data, SCHEMAS[section], f"{self.sources[section].name} (override {dotted_key})")
        fields = {s: getattr(self, s) for s in SECTIONS}
        fields[section] = clean
        return Config(**fields, aero=self.aero, sources=self.sources)

    def digest(self) -> str:
        """SHA-256 over the canonical content of every section: identifies the model a result came from.
        Computed once (a Config is not changed after it is made: with_value makes a new one)."""
        if "_digest" not in self.__dict__:
            h = hashlib.sha256()
            for name in (*SECTIONS, "aero"):
                h.update(name.encode())
                h.update(repr(_canonical(without_defaults(getattr(self, name), SCHEMAS.get(name)))).encode())
            object.__setattr__(self, "_digest", h.hexdigest())
        return self.__dict__["_digest"]


def _canonical(x: Any) -> Any:
    if isinstance(x, dict):
        return tuple(sorted((k, _canonical(v)) for k, v in x.items()))
    if isinstance(x, list):
        return tuple(_canonical(v) for v in x)
    return x


def resolve_shipped(spec: str, shipped: tuple, directory: Path, what: str) -> Path:
    """The TOML file a `what` spec names: a shipped one's name (in directory) or a path."""
    if spec in shipped:
        return directory / f"{spec}.toml"
    path = Path(spec)
    if not path.exists():
        raise ConfigError(f"{what} {spec!r}: no such file, and not a shipped {what} ({', '.join(shipped)})")
    return path


def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not UTF-8 text") from None


def _load_aero(aircraft_path: Path, relative: str) -> tuple[dict, Path]:
    base = aircraft_path.parent.resolve()
    path = (base / relative).resolve()
    if not path.is_relative_to(base):
        raise ConfigError(
            f"{aircraft_path.name}: key 'aero.tables': {relative!r} leaves the directory of the "
            f"aircraft file; give a path inside {base}"
        )
    aero = validate(_read_toml(path), files.AERO, path.name)
    grid = aero["grid"]
    n_alpha, n_beta = len(grid["alpha_deg"]), len(grid["beta_deg"])

    def shape(key: str, rows: list, n_rows: int, n_cols: int) -> None:
        got = (len(rows), len(rows[0]) if isinstance(rows[0], list) else 0)
        if got != (n_rows, n_cols):
            raise ConfigError(
                f"{path.name}: key {key!r}: table is {got[0]} x {got[1]}, expected {n_rows} x {n_cols} "
                f"(rows: alpha grid; columns: the table's second grid)"
            )

    for c in files.COEFFICIENTS:
        shape(f"base.{c}.values", aero["base"][c]["values"], n_alpha, n_beta)
        for axis in files.CONTROL_AXES:
            shape(f"{axis}.{c}.values", aero[axis][c]["values"], n_alpha, len(grid[f"{axis}_deg"]))
        for k in ("p", "q", "r"):
            if len(aero[f"rate_{k}"][c]) != n_alpha:
                raise ConfigError(
                    f"{path.name}: key 'rate_{k}.{c}': {len(aero[f'rate_{k}'][c])} values, "
                    f"expected {n_alpha} (one per alpha)"
                )
    return aero, path


def _check_consistency(cfg: dict, sources: dict) -> None:
    """Cross-file and cross-key rules that a per-key range cannot express."""
    env = cfg["environment"]["air_wake"]
    for table in ("burble", "random"):
        x = env[f"{table}_x_m"]
        for key in [k for k in env if k.startswith(table + "_") and k != f"{table}_x_m"]:
            if len(env[key]) != len(x):
                raise ConfigError(
                    f"{sources['environment'].name}: key 'air_wake.{key}': {len(env[key])} values, "
                    f"expected {len(x)} (one per entry of air_wake.{table}_x_m)"
                )
    carrier = cfg["carrier"]
    aim = carrier["approach"]["aim_point_from_ramp_m"]
    if aim >= carrier["deck"]["landing_area_length_m"]:
        raise ConfigError(
            f"{sources['carrier'].name}: key 'approach.aim_point_from_ramp_m': {aim} is beyond the "
            f"landing area; expected less than deck.landing_area_length_m"
        )
    sc = cfg["scenario"]
    for gear in ("main", "nose"):
        g = cfg["landing_gear"][gear]
        for grid, values in (("oil_stroke_m", "oil_coefficient_N_s2_m2"), ("tire_deflection_m", "tire_force_N")):
            if len(g[values]) != len(g[grid]):
                raise ConfigError(f"{sources['landing_gear'].name}: key '{gear}.{values}': {len(g[values])} values, "
                                  f"expected {len(g[grid])} (one per entry of {gear}.{grid})")
        if g["gas_volume_m3"] <= g["gas_area_m2"] * g["stroke_m"]:
            raise ConfigError(f"{sources['landing_gear'].name}: key '{gear}.gas_volume_m3': must exceed "
                              f"gas_area_m2 x stroke_m = {g['gas_area_m2'] * g['stroke_m']:.4g} (the gas would vanish)")
    if cfg["arresting_gear"]["wires"]["count"] > len(carrier["wires"]["distance_from_ramp_m"]):
        raise ConfigError(f"{sources['arresting_gear'].name}: key 'wires.count': more wires than "
                          f"carrier wires.distance_from_ramp_m lists")
    for case in ("approach", "trim", "arrest"):
        for key in ("log_interval_s", "environment_interval_s"):
            if key in sc[case] and sc[case][key] < sc[case]["dt_s"]:
                raise ConfigError(f"{sources['scenario'].name}: key '{case}.{key}': shorter than {case}.dt_s")


def load_config(config_dir: str | Path | None = None, **paths: str | Path | None) -> Config:
    """Load and validate a configuration.

    config_dir: a directory whose aircraft.toml, control.toml, ... replace the shipped ones.
    paths: aircraft=..., control=..., carrier=..., environment=..., scenario=... single files that win
        over both.
    """
    unknown = set(paths) - set(SECTIONS)
    if unknown:
        raise ConfigError(f"unknown configuration file kind {sorted(unknown)[0]!r}; allowed: {', '.join(SECTIONS)}")
    if config_dir is not None and not Path(config_dir).is_dir():
        raise ConfigError(f"{config_dir}: configuration directory not found")
    sources: dict[str, Path] = {}
    raw: dict[str, dict] = {}
    for name in SECTIONS:
        chosen = paths.get(name)
        if chosen is not None:
            path = Path(chosen)
        elif config_dir is not None and (Path(config_dir) / f"{name}.toml").is_file():
            path = Path(config_dir) / f"{name}.toml"
        else:
            path = DATA_DIR / f"{name}.toml"
        sources[name] = path
        raw[name] = validate(_read_toml(path), SCHEMAS[name], path.name)
    aero, aero_path = _load_aero(sources["aircraft"], raw["aircraft"]["aero"]["tables"])
    sources["aero"] = aero_path
    _check_consistency(raw, sources)
    return Config(**raw, aero=aero, sources=sources)


_KEY_CHUNK = re.compile(r"[A-Za-z0-9_\-]+")


def load_hil_settings(path: str | Path | None = None) -> dict:
    """The HIL runtime's settings (hil.toml: rates, links, failsafes, sensors), validated. Kept
    apart from Config: they do not change the physical model, so not its digest either."""
    p = DATA_DIR / "hil.toml" if path is None else Path(path)
    data = validate(_read_toml(p), files.HIL, p.name)
    if not _KEY_CHUNK.fullmatch(data["vehicle"]):
        raise ConfigError(f"{p.name}: key 'vehicle': {data['vehicle']!r} is not a Zenoh key chunk; expected letters, "
                          "digits, '_' or '-'")
    key = data["px4"]["signing_key_hex"]
    if key and not re.fullmatch(r"[0-9a-fA-F]{64}", key):
        raise ConfigError(f"{p.name}: key 'px4.signing_key_hex': expected 64 hex digits (a 32-byte key) or \"\" for none")
    axes = data["pilot"]["gamepad_axes"]
    if any(a != int(a) for a in axes) or len(set(axes)) != 3:
        raise ConfigError(f"{p.name}: key 'pilot.gamepad_axes': {axes}: expected three different whole SDL axis "
                          "indices (pitch, roll, yaw)")
    data["pilot"]["gamepad_axes"] = [int(a) for a in axes]
    cfgfile = data["zenoh"]["config_file"]
    if cfgfile:  # beside the hil.toml first, then as given; kept absolute, so any working directory finds it
        found = next((c for c in (p.parent / cfgfile, Path(cfgfile)) if c.is_file()), None)
        if found is None:
            raise ConfigError(f"{p.name}: key 'zenoh.config_file': {cfgfile}: file not found")
        data["zenoh"]["config_file"] = str(found.resolve())
    return data
