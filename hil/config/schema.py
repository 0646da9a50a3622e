"""Declarative schemas for the TOML configuration files and their validation.

A schema is a nested dict: a key maps either to a nested schema (a TOML table) or to a `Field`
(a leaf). Validation rejects unknown keys, missing keys, wrong types and out-of-range values, and
every error names the file, the dotted key and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


class ConfigError(ValueError):
    """A configuration file is malformed; the message names the file, the key and what is allowed."""


@dataclass(frozen=True)
class Field:
    """One leaf value.

    kind: "float", "int", "bool", "str", "strs" (list of strings), "floats" (list of numbers),
    "table" (list of equal-length rows of numbers), "pid" (table kp/ki/kd).
    lo/hi: inclusive range for numbers (each element of a list); None for unbounded.
    length: required list length for "floats" (None: any length >= min_length).
    choices: allowed values for "str".
    """

    kind: str
    lo: float | None = None
    hi: float | None = None
    length: int | None = None
    min_length: int = 1
    choices: tuple[str, ...] | None = None
    increasing: bool = False
    default: Any = None  # the value of an optional key (None: the key is required); a tuple for a list

    def is_default(self, value: Any) -> bool:
        """Whether value is this optional key's default (configuration digests leave such keys out)."""
        if self.default is None:
            return False
        return (list(value) == list(self.default)) if isinstance(self.default, tuple) else value == self.default

    def allowed(self) -> str:
        if self.kind == "bool":
            return "true or false"
        if self.kind == "strs":
            return "a list of strings"
        if self.kind == "str":
            return "one of " + ", ".join(repr(c) for c in self.choices) if self.choices else "a string"
        if self.kind == "pid":
            return "a table {kp, ki, kd} of numbers >= 0"
        if self.kind == "table":
            return "a list of equal-length rows of numbers in [-100, 100]"
        rng = f"[{_fmt(self.lo)}, {_fmt(self.hi)}]"
        if self.kind in ("float", "int"):
            return f"{'an integer' if self.kind == 'int' else 'a number'} in {rng}"
        n = f"{self.length}" if self.length is not None else f"at least {self.min_length}"
        inc = ", strictly increasing" if self.increasing else ""
        return f"a list of {n} numbers, each in {rng}{inc}"


def _fmt(v: float | None) -> str:
    return "unbounded" if v is None else f"{v:g}"


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _index(where: str, i: int) -> str:
    """The location of element i of the list at `where` ("file: key 'a.b'" -> "file: key 'a.b[i]'")."""
    return f"{where[:-1]}[{i}]'" if where.endswith("'") else f"{where}[{i}]"


def _check_number(v: Any, f: Field, where: str) -> float:
    if f.kind == "int":
        if not isinstance(v, int) or isinstance(v, bool):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
    elif not _is_number(v):
        raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
    if not math.isfinite(float(v)):
        raise ConfigError(f"{where}: value {v!r} is not finite; expected {f.allowed()}")
    if (f.lo is not None and v < f.lo) or (f.hi is not None and v > f.hi):
        raise ConfigError(f"{where}: value {v!r} out of range; expected {f.allowed()}")
    return v


def _check_leaf(v: Any, f: Field, where: str) -> Any:
    if f.kind in ("float", "int"):
        out = _check_number(v, f, where)
        return float(out) if f.kind == "float" else int(out)
    if f.kind == "bool":
        if not isinstance(v, bool):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        return v
    if f.kind == "str":
        if not isinstance(v, str) or (f.choices and v not in f.choices):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        return v
    if f.kind == "strs":
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        return list(v)
    if f.kind == "floats":
        if not isinstance(v, list):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        if (f.length is not None and len(v) != f.length) or len(v) < f.min_length:
            raise ConfigError(f"{where}: expected {f.allowed()}, got {len(v)} values")
        elem = Field("float", f.lo, f.hi)
        out = [float(_check_number(x, elem, _index(where, i))) for i, x in enumerate(v)]
        if f.increasing and any(b <= a for a, b in zip(out, out[1:])):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        return out
    if f.kind == "table":
        if not isinstance(v, list) or not v or not all(isinstance(r, list) for r in v):
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        row = Field("floats", -100.0, 100.0, length=len(v[0]))
        return [_check_leaf(r, row, _index(where, i)) for i, r in enumerate(v)]
    if f.kind == "pid":
        if not isinstance(v, dict) or set(v) != {"kp", "ki", "kd"}:
            raise ConfigError(f"{where}: expected {f.allowed()}, got {v!r}")
        gain = Field("float", 0.0, 1.0e4)
        return {k: float(_check_number(v[k], gain, f"{where}.{k}")) for k in ("kp", "ki", "kd")}
    raise AssertionError(f"unknown field kind {f.kind}")


def _validate_table(data: Any, schema: dict, filename: str, prefix: str) -> dict:
    where = f"{filename}: {'key ' + repr(prefix) if prefix else 'top level'}"
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a table, got {data!r}")
    unknown = sorted(set(data) - set(schema))
    if unknown:
        raise ConfigError(
            f"{filename}: unknown key {prefix + '.' if prefix else ''}{unknown[0]!r}; "
            f"allowed keys here: {', '.join(sorted(schema))}"
        )
    out = {}
    for key, sub in schema.items():
        dotted = f"{prefix}.{key}" if prefix else key
        if key not in data and isinstance(sub, Field) and sub.default is not None:
            default = list(sub.default) if isinstance(sub.default, tuple) else sub.default
            out[key] = _check_leaf(default, sub, f"{filename}: key {dotted!r}")
            continue
        if key not in data:
            what = sub.allowed() if isinstance(sub, Field) else "a table"
            raise ConfigError(f"{filename}: missing key {dotted!r}; expected {what}")
        if isinstance(sub, Field):
            out[key] = _check_leaf(data[key], sub, f"{filename}: key {dotted!r}")
        else:
            out[key] = _validate_table(data[key], sub, filename, dotted)
    return out


def validate(data: dict, schema: dict, filename: str) -> dict:
    """Validate parsed TOML `data` against `schema`; return a clean copy (floats as float)."""
    return _validate_table(data, schema, filename, "")


def without_defaults(data: Any, schema: Any) -> Any:
    """data less its optional keys that hold their defaults (what identifies a configuration: adding
    an optional key leaves the digests of the configurations that do not use it unchanged)."""
    if not isinstance(schema, dict) or not isinstance(data, dict):
        return data
    return {k: without_defaults(v, schema.get(k)) for k, v in data.items()
            if not (isinstance(schema.get(k), Field) and schema[k].is_default(v))}

