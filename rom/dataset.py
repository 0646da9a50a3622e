"""Training datasets: one HDF5 file per run, a JSON manifest, and an index file with one group per run.

Layout of a dataset directory:
- `runs/<run_id>.h5`: the run's group `/<run_id>` (conditions as attributes of `conditions`, the
  arrays below, attributes schema, kind, sweep, code_version, model_hash, case_model_hash, summary,
  parts, segments and a SHA-256 `checksum` over every array and attribute of the group);
- `manifest.json`: the sweep, the model hash, and every run's status (done, failed with its error);
- `dataset.h5`: `/runs/<run_id>` external links to each done run's group (open one file, see all).

Arrays of a run (rows at the sample interval; columns named in each dataset's `columns` attribute):
`t_s`; `airframe/state` (CG position, velocity [frame], attitude quaternion body -> frame, scalar
first, body rates); `interface/<component>/...` (each component's interface kinematics and the
wrench on the airframe, or the cable's pull on the throat); `diagnostics`; `energy`;
`snapshots/<segment>/...` (full state u, v, a, node rotation vectors, element forces, and the
model's x0, dof and mass) at the snapshot interval.

Every write goes to a temporary name beside the target and is renamed into place once complete, so a
killed writer leaves either the whole run or nothing. The HDF5 files are made in memory and written
as bytes: HDF5 itself never meets a failing write (on a full disk libhdf5 raised from its destructors
and then crashed the process), and a write that fails is a DatasetWriteError naming the file, with
the temporary file removed.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import uuid
from pathlib import Path

import h5py
import numpy as np

from .hdf5_probe import require_readable

DATASET_SCHEMA = "tailhook.dataset/1"
MANIFEST_SCHEMA = "tailhook.manifest/1"
COMPRESS_MIN_SIZE = 4096  # arrays at least this many elements are stored gzip-compressed


class DatasetError(ValueError):
    """A dataset file that cannot be used: names the file and what is wrong."""


class DatasetWriteError(DatasetError):
    """A dataset file that could not be written (a full disk, a quota, an I/O error): names the file.
    The run is not at fault: a sweep stops and leaves it to run again."""


def tmp_beside(path: Path) -> Path:
    return path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")


def replace_atomic(tmp: Path, path: Path) -> None:
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_bytes_atomic(path: Path, data) -> None:
    """data (bytes) into path through a temporary file beside it, renamed into place once written and
    synced; DatasetWriteError naming path if that fails (the temporary file removed)."""
    path = Path(path)
    tmp = tmp_beside(path)
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        replace_atomic(tmp, path)
    except OSError as exc:
        raise DatasetWriteError(f"{path}: could not be written ({exc.strerror or exc})") from None
    finally:
        if tmp.exists():
            tmp.unlink()


def h5_image(build) -> bytes:
    """The bytes of an HDF5 file made in memory by build(fh)."""
    with h5py.File(f"mem-{uuid.uuid4().hex}.h5", "w", driver="core", backing_store=False) as fh:
        build(fh)
        fh.flush()
        return fh.id.get_file_image()


def write_json_atomic(path: Path, data: dict) -> None:
    write_bytes_atomic(path, json.dumps(data, indent=1, sort_keys=True).encode())


def _attr_text(value) -> str:
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "OSU":  # strings: by value (an object array's bytes are pointers)
            return repr([v.decode() if isinstance(v, bytes) else str(v) for v in value.ravel()])
        return f"{value.dtype}{value.shape}{value.tobytes().hex()}"
    if isinstance(value, bytes):
        return value.decode()
    return repr(value.item() if isinstance(value, np.generic) else value)


def _names(group, prefix: str = "") -> list[str]:
    """Every member's path under the group, each link name included (h5py's visit shows a
    hard-linked object once)."""
    out = []
    for key in group:
        obj = group[key]
        out.append(prefix + key)
        if isinstance(obj, h5py.Group):
            out += _names(obj, prefix + key + "/")
    return out


def group_checksum(group) -> str:
    """SHA-256 over the group's arrays (name, dtype, shape, bytes) and attributes (but `checksum`),
    in name order."""
    h = hashlib.sha256()
    for name in ["", *sorted(_names(group))]:
        obj = group[name] if name else group
        h.update(f"<{name}>".encode())
        for key in sorted(obj.attrs):
            if name == "" and key == "checksum":
                continue
            h.update(f"{key}={_attr_text(obj.attrs[key])};".encode())
        if isinstance(obj, h5py.Dataset):
            data = obj[()]
            h.update(f"{data.dtype}{data.shape}".encode())
            h.update(np.ascontiguousarray(data).tobytes())
    return h.hexdigest()


def write_run(path: Path, run_id: str, attrs: dict, conditions: dict, arrays: dict, links: dict) -> str:
    """Write one run file atomically; returns its checksum. arrays: name -> array or (array,
    column names); links: name -> name of an array it shows again (a hard link)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    checksum = None

    def build(fh):
        nonlocal checksum
        fh.attrs["schema"] = DATASET_SCHEMA
        g = fh.create_group(run_id)
        for key, value in attrs.items():
            g.attrs[key] = value
        g.attrs["schema"] = DATASET_SCHEMA
        c = g.create_group("conditions")
        for key, value in conditions.items():
            c.attrs[key] = value
        for name, value in arrays.items():
            data, columns = value if isinstance(value, tuple) else (value, None)
            data = np.asarray(data)
            opts = {"compression": "gzip", "compression_opts": 4, "shuffle": True} if (
                data.size >= COMPRESS_MIN_SIZE) else {}
            ds = g.create_dataset(name, data=data, **opts)
            if columns is not None:
                ds.attrs["columns"] = list(columns)
        for name, target in links.items():
            g[name] = g[target]
        checksum = group_checksum(g)
        g.attrs["checksum"] = checksum

    write_bytes_atomic(path, h5_image(build))
    return checksum


def verify_run(path: Path, run_id: str | None = None) -> str:
    """Check a run file's schema and checksum; returns the checksum. Raises DatasetError naming the
    file and what is wrong."""
    path = Path(path)
    run_id = run_id or path.stem
    require_readable(path, DatasetError, "run file missing", "not a readable HDF5 run file (truncated or corrupt)")
    try:
        with h5py.File(path, "r") as fh:
            schema = fh.attrs.get("schema")
            if schema != DATASET_SCHEMA:
                raise DatasetError(f"{path}: schema {schema!r}, this version reads {DATASET_SCHEMA!r}")
            if run_id not in fh:
                raise DatasetError(f"{path}: no group /{run_id} (the file holds {sorted(fh)})")
            g = fh[run_id]
            stored = g.attrs.get("checksum")
            if stored is None:
                raise DatasetError(f"{path}: run {run_id} has no checksum (an incomplete write)")
            actual = group_checksum(g)
    except DatasetError:
        raise
    except (OSError, KeyError, ValueError, RuntimeError, TypeError) as exc:
        raise DatasetError(f"{path}: not a readable HDF5 run file (truncated or corrupt): {exc}") from None
    if actual != stored:
        raise DatasetError(f"{path}: checksum mismatch (stored {stored[:12]}..., contents give {actual[:12]}...): "
                           "the file was changed or damaged after it was written")
    return stored


def read_run(path: Path, run_id: str | None = None) -> dict:
    """A verified run as plain data: attrs, conditions, and every array (name -> ndarray; columns
    under name + ':columns')."""
    path = Path(path)
    run_id = run_id or path.stem
    verify_run(path, run_id)
    out: dict = {"arrays": {}}
    with h5py.File(path, "r") as fh:
        g = fh[run_id]
        out["attrs"] = {k: _plain(v) for k, v in g.attrs.items()}
        out["conditions"] = {k: _plain(v) for k, v in g["conditions"].attrs.items()}

        for name in _names(g):
            obj = g[name]
            if isinstance(obj, h5py.Dataset):
                out["arrays"][name] = obj[()]
                if "columns" in obj.attrs:
                    out["arrays"][name + ":columns"] = [str(c) for c in obj.attrs["columns"]]
    for key in ("summary", "parts", "segments"):
        if key in out["attrs"]:
            out["attrs"][key] = json.loads(out["attrs"][key])
    return out


def _plain(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, bytes):
        return v.decode()
    return v


def manifest_path(out_dir: Path) -> Path:
    return Path(out_dir) / "manifest.json"


def load_manifest(out_dir: Path) -> dict | None:
    path = manifest_path(out_dir)
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: not a valid manifest ({exc}); the run files are kept: move the manifest "
                           "aside and run again to rebuild it from them") from None
    if not isinstance(data, dict) or data.get("schema") != MANIFEST_SCHEMA:
        found = data.get("schema") if isinstance(data, dict) else type(data).__name__
        raise DatasetError(f"{path}: manifest schema {found!r}, this version reads {MANIFEST_SCHEMA!r}")
    problem = _manifest_problem(data)
    if problem:
        raise DatasetError(f"{path}: not a valid manifest: {problem}; the run files are kept: move the manifest "
                           "aside and run again to rebuild it from them")
    return data


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _manifest_problem(m: dict) -> str | None:
    """What is wrong with a manifest's layout (what the dataset tools read), or None."""
    if not (isinstance(m.get("sweep"), dict) and isinstance(m["sweep"].get("name"), str)):
        return "'sweep' must be a table with a 'name'"
    if not isinstance(m.get("model_hash"), str) or not isinstance(m.get("code_version"), str):
        return "'model_hash' and 'code_version' must be texts"
    ranges = m.get("ranges")
    if not isinstance(ranges, dict) or not all(
            isinstance(r, dict) and all(isinstance(v, list) and len(v) == 2 and all(map(_number, v)) for v in r.values())
            for r in ranges.values()):
        return "'ranges' must map each kind to conditions of [low, high] numbers"
    runs = m.get("runs")
    if not isinstance(runs, dict):
        return "'runs' must be a table"
    for rid, r in runs.items():
        if not RUN_ID.fullmatch(rid) or not isinstance(r, dict) or r.get("run_id") != rid:
            return f"run {rid!r}: not a sweep's run name (kind-NNNN) with its entry"
        if r.get("status") not in ("pending", "done", "failed") or not isinstance(r.get("kind"), str):
            return f"run {rid!r}: 'status' must be pending, done or failed and 'kind' a text"
        if not isinstance(r.get("conditions"), dict) or not all(map(_number, r["conditions"].values())):
            return f"run {rid!r}: 'conditions' must map names to numbers"
        if not all(r.get(k) is None or isinstance(r[k], str) for k in ("error", "checksum")):
            return f"run {rid!r}: 'error' and 'checksum' must be texts or null"
        if not all(r.get(k) is None or _number(r[k]) for k in ("wall_s", "energy_balance_error")):
            return f"run {rid!r}: 'wall_s' and 'energy_balance_error' must be numbers or null"
    return None


def write_index(out_dir: Path, run_ids: list[str]) -> Path:
    """dataset.h5: /runs/<run_id> external links to each run's group (atomic)."""
    path = Path(out_dir) / "dataset.h5"

    def build(fh):
        fh.attrs["schema"] = DATASET_SCHEMA
        g = fh.create_group("runs")
        for rid in sorted(run_ids):
            g[rid] = h5py.ExternalLink(f"runs/{rid}.h5", f"/{rid}")

    write_bytes_atomic(path, h5_image(build))
    return path


RUN_ID = re.compile(r"[a-z_]+-[0-9]{4,}")  # what sweeps name runs (hil/datagen/sweep.py): kind-NNNN


def run_file(out_dir: Path, run_id: str) -> Path:
    """The run's file in a dataset directory. run_id comes from a manifest or index someone may
    have handed over: a name that is not a sweep's run name (a path, '..') is refused, so that no
    run is read or written outside out_dir/runs."""
    if not isinstance(run_id, str) or not RUN_ID.fullmatch(run_id):
        raise DatasetError(f"{Path(out_dir)}: run id {run_id!r} is not a sweep's run name (kind-NNNN); a dataset "
                           "names no file outside its runs/ directory")
    return Path(out_dir) / "runs" / f"{run_id}.h5"


def read_landing(out_dir: Path, run_id: str) -> tuple[dict, dict]:
    """The manifest of the dataset at out_dir and its landing run run_id (read_run's); a clear error
    where out_dir is not a dataset or run_id none of its landings."""
    man = load_manifest(Path(out_dir))
    if man is None:
        raise DatasetError(f"{out_dir}: no manifest.json here: not a dataset directory")
    if run_id not in man["runs"] or man["runs"][run_id]["kind"] != "landing":
        raise DatasetError(f"{out_dir}: no landing run {run_id!r}; its landings: "
                           + ", ".join(sorted(r for r, e in man["runs"].items() if e["kind"] == "landing")))
    return man, read_run(run_file(out_dir, run_id), run_id)


def dataset_bytes(out_dir: Path) -> int:
    return sum(p.stat().st_size for p in Path(out_dir).rglob("*") if p.is_file())


COVERAGE_BINS = 10
SUSPECT_ENERGY_ERROR = 0.01  # a run whose energy balance is off by more than this (of the kinetic energy)


def is_suspect(entry: dict) -> bool:
    """A manifest entry's run whose energy balance is off by more than SUSPECT_ENERGY_ERROR: its
    full-order solution went wrong somewhere."""
    return abs(entry.get("energy_balance_error") or 0.0) > SUSPECT_ENERGY_ERROR


def dataset_info(out_dir: Path) -> dict:
    """Counts, coverage of each condition range (done runs, per kind), failures, runs whose energy
    balance is off (`suspect`: the full-order solution went wrong somewhere) and size on disk."""
    out_dir = Path(out_dir)
    man = load_manifest(out_dir)
    if man is None:
        raise DatasetError(f"{out_dir}: no manifest.json here: not a dataset directory (make one with "
                           "`tailhook datagen SWEEP --out DIR`)")
    runs = man["runs"]
    done = [r for r in runs.values() if r["status"] == "done"]
    failed = [r for r in runs.values() if r["status"] == "failed"]
    coverage: dict = {}
    for kind, ranges in man["ranges"].items():
        kd = [r for r in done if r["kind"] == kind]
        cov = {}
        for key, (lo, hi) in ranges.items():
            vals = np.array([r["conditions"][key] for r in kd], dtype=float)
            if vals.size == 0 or hi <= lo:
                frac = 0.0 if vals.size == 0 else 1.0
            else:
                bins = np.clip(((vals - lo) / (hi - lo) * COVERAGE_BINS).astype(int), 0, COVERAGE_BINS - 1)
                frac = np.unique(bins).size / COVERAGE_BINS
            cov[key] = {"range": [lo, hi], "min": float(vals.min()) if vals.size else None,
                        "max": float(vals.max()) if vals.size else None, "filled_fraction": float(frac)}
        coverage[kind] = {"runs_done": len(kd), "conditions": cov}
    return {
        "dataset": str(out_dir),
        "sweep": man["sweep"]["name"],
        "model_hash": man["model_hash"],
        "runs_total": len(runs),
        "runs_done": len(done),
        "runs_failed": len(failed),
        "runs_pending": len(runs) - len(done) - len(failed),
        "bytes": dataset_bytes(out_dir),
        "coverage": coverage,
        "failures": [{"run_id": r["run_id"], "error": r["error"]} for r in failed],
        "suspect": [{"run_id": r["run_id"], "energy_balance_error": r["energy_balance_error"]} for r in done
                    if is_suspect(r)],
        "wall_s_total": float(sum(r.get("wall_s") or 0.0 for r in done)),
    }
