"""Reduced-order-model artifacts: one HDF5 file per model set (POD bases or trained networks).

Layout: root attributes `schema`, `kind` (one of ARTIFACT_KINDS), `meta` (JSON: provenance,
training settings, validation metrics, per-component settings) and a SHA-256 `checksum` over the
other attributes and every array (name, dtype, shape, bytes); arrays under
`/components/<component>/<array>`. Arrays are numeric only (no pickled objects, no strings).

Writes go to a temporary name beside the target and are renamed into place once complete, so a
failed or killed writer leaves the previous file (or none) in place.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from .dataset import group_checksum, replace_atomic, tmp_beside
from .hdf5_probe import require_readable

ARTIFACT_SCHEMA = "tailhook.rom/1"
ARTIFACT_KINDS = ("pod", "neural")
NUMERIC_KINDS = "biuf"  # numpy dtype kinds allowed in an artifact: bool, int, unsigned, float


class ArtifactError(ValueError):
    """An artifact that cannot be written or used: names the file, what is wrong, what is expected."""


@dataclass(frozen=True)
class Artifact:
    """A loaded, verified artifact; components: component name -> array name -> read-only array."""

    kind: str
    components: dict[str, dict[str, np.ndarray]]
    meta: dict
    path: str


def _check_kind(path: Path, kind) -> None:
    if kind not in ARTIFACT_KINDS:
        raise ArtifactError(f"{path}: artifact kind {kind!r} unknown; allowed: {', '.join(ARTIFACT_KINDS)}")


def _check_name(path: Path, what: str, name) -> None:
    if not isinstance(name, str) or name in ("", ".") or "/" in name:
        raise ArtifactError(f"{path}: {what} name {name!r} not allowed; expected non-empty text without '/' "
                            "(and not '.')")


def _numeric(path: Path, where: str, value) -> np.ndarray:
    try:
        data = np.asarray(value)
    except ValueError as exc:  # ragged nested sequences
        raise ArtifactError(f"{path}: array {where} is not a regular array ({exc}); expected a numeric "
                            "numpy array") from None
    if data.dtype.kind not in NUMERIC_KINDS:
        raise ArtifactError(f"{path}: array {where} has dtype {data.dtype}; allowed: float, int or bool arrays "
                            "(no object or string arrays)")
    return data


def save_artifact(path, kind: str, components: dict, meta: dict) -> None:
    """Validate and write an artifact atomically (an existing file at path is kept if anything fails).
    components: component name -> array name -> numeric array; meta: JSON-serialisable dict."""
    path = Path(path)
    _check_kind(path, kind)
    if not isinstance(meta, dict):
        raise ArtifactError(f"{path}: meta is a {type(meta).__name__}; expected a dict")
    try:
        meta_json = json.dumps(meta, sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise ArtifactError(f"{path}: meta is not JSON-serialisable ({exc}); expected plain dicts, lists, "
                            "text, numbers, booleans and None") from None
    checked: dict[str, dict[str, np.ndarray]] = {}
    for cname, arrays in components.items():
        _check_name(path, "component", cname)
        if not isinstance(arrays, dict):
            raise ArtifactError(f"{path}: component {cname!r} is a {type(arrays).__name__}; expected a dict "
                                "of array name -> array")
        checked[cname] = {}
        for aname, value in arrays.items():
            _check_name(path, f"array (component {cname!r})", aname)
            checked[cname][aname] = _numeric(path, f"{cname}/{aname}", value)

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = tmp_beside(path)
    try:
        with h5py.File(tmp, "w") as fh:
            fh.attrs["schema"] = ARTIFACT_SCHEMA
            fh.attrs["kind"] = kind
            fh.attrs["meta"] = meta_json
            g = fh.create_group("components")
            for cname, arrays in checked.items():
                c = g.create_group(cname)
                for aname, data in arrays.items():
                    c.create_dataset(aname, data=data)
            fh.attrs["checksum"] = group_checksum(fh)
        replace_atomic(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _read_components(path: Path, fh) -> dict[str, dict[str, np.ndarray]]:
    extra = sorted(set(fh) - {"components"})
    if extra or not isinstance(fh.get("components"), h5py.Group):
        raise ArtifactError(f"{path}: malformed layout: root holds {sorted(fh)}; expected only the group "
                            "/components")
    out: dict[str, dict[str, np.ndarray]] = {}
    for cname, c in fh["components"].items():
        if not isinstance(c, h5py.Group):
            raise ArtifactError(f"{path}: malformed layout: /components/{cname} is not a group; expected "
                                "/components/<component>/<array>")
        out[cname] = {}
        for aname, ds in c.items():
            if not isinstance(ds, h5py.Dataset) or ds.dtype.kind not in NUMERIC_KINDS:
                raise ArtifactError(f"{path}: malformed layout: /components/{cname}/{aname} is not a numeric "
                                    "array; expected float, int or bool datasets")
            data = np.asarray(ds[()])
            data.flags.writeable = False
            out[cname][aname] = data
    return out


def load_artifact(path, kind: str | None = None) -> Artifact:
    """Read and verify an artifact (schema, kind, checksum, layout); kind, when given, must match."""
    path = Path(path)
    require_readable(path, ArtifactError, "artifact file missing; expected a file written by save_artifact",
                     "not a readable HDF5 artifact (truncated, corrupt or another format)")
    try:
        with h5py.File(path, "r") as fh:
            schema = fh.attrs.get("schema")
            if schema != ARTIFACT_SCHEMA:
                raise ArtifactError(f"{path}: schema {schema!r} found; this version reads {ARTIFACT_SCHEMA!r}")
            found = fh.attrs.get("kind")
            _check_kind(path, found)
            if kind is not None and found != kind:
                raise ArtifactError(f"{path}: artifact kind {found!r}; expected {kind!r}")
            stored = fh.attrs.get("checksum")
            if stored is None:
                raise ArtifactError(f"{path}: no checksum attribute (an incomplete write); expected one "
                                    "written by save_artifact")
            actual = group_checksum(fh)
            if actual != stored:
                raise ArtifactError(f"{path}: checksum mismatch (stored {str(stored)[:12]}..., contents give "
                                    f"{actual[:12]}...): the file was modified or corrupt after it was written")
            try:
                meta = json.loads(fh.attrs.get("meta"))
            except (TypeError, ValueError) as exc:
                raise ArtifactError(f"{path}: meta attribute is not JSON ({exc}); expected a JSON object") from None
            if not isinstance(meta, dict):
                raise ArtifactError(f"{path}: meta is a JSON {type(meta).__name__}; expected a JSON object")
            components = _read_components(path, fh)
    except ArtifactError:
        raise
    except (OSError, KeyError, ValueError, RuntimeError, TypeError) as exc:
        raise ArtifactError(f"{path}: not a readable HDF5 artifact (truncated, corrupt or another format): "
                            f"{exc}") from None
    return Artifact(kind=str(found), components=components, meta=meta, path=str(path))
