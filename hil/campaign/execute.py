"""Running a campaign into a results directory: local worker processes or a Dask cluster, resumable.

Landings go out in chunks (settings.chunk_landings); a finished chunk comes back to the client,
which writes it (atomically) as chunks/chunk-NNNNN.json. A rerun of the same command keeps every
chunk that reads back whole and belongs to this campaign, and runs the rest; the table
(landings.h5) is made from the chunks once all are there, so a campaign killed and resumed gives
the table of one run straight through. Every landing is a pure function of its conditions, which are
drawn up front from the campaign's seed: the same seed gives the same table on one machine (bar
each landing's wall_s). A worker loads the ROM once and keeps it for every chunk it runs.
"""

from __future__ import annotations

import json
import math
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from importlib.metadata import version
from pathlib import Path

import numpy as np

from rom.dataset import DatasetError, h5_image, write_bytes_atomic, write_json_atomic

from ..config import Config, ConfigError
from ..datagen.execute import code_version
from .landing import OUTCOMES, RESULTS, fly_landing
from .spec import LIMITS, Campaign

CAMPAIGN_FILE = "campaign.json"
TABLE_FILE = "landings.h5"
TABLE_SCHEMA = "tailhook.campaign-table/1"
VERSIONED = ("numpy", "numba", "scipy", "h5py")

_WORKER_ROM: dict = {}  # (artifact path, configuration digest) -> hil.roms.LoadedRom, one per worker process


def _rom(cfg: Config, rom_path: str | None):
    from ..roms import load_rom

    key = (rom_path, cfg.digest())
    if key not in _WORKER_ROM:
        _WORKER_ROM.clear()
        _WORKER_ROM[key] = load_rom(rom_path, cfg)
    return _WORKER_ROM[key]


def run_chunk(cfg: Config, rom_path: str | None, conditions: list, controllers: dict, gate_range_m: float) -> list:
    """Worker side: the landings of one chunk; returns their RESULTS rows."""
    rom = _rom(cfg, rom_path)
    return [fly_landing(cfg, rom, cond, controllers, gate_range_m) for cond in conditions]


def chunk_path(out: Path, k: int) -> Path:
    return out / "chunks" / f"chunk-{k:05d}.json"


def chunks_of(campaign: Campaign) -> list[range]:
    c = campaign.settings["chunk_landings"]
    return [range(s, min(s + c, campaign.landings)) for s in range(0, campaign.landings, c)]


INTEGER_RESULTS = ("outcome", "wire", "envelope_frames_outside", "conditions_outside")


def _row_ok(row) -> bool:
    """A result row as fly_landing makes it: every RESULTS value a number (the integer ones whole and
    in range), `error` None or text."""
    if not isinstance(row, dict) or set(row) != {*RESULTS, "error"}:
        return False
    if not (row["error"] is None or isinstance(row["error"], str)):
        return False
    for k in RESULTS:
        v = row[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return False
        if k in INTEGER_RESULTS and (not isinstance(v, int) or not 0 <= v < 2**31):
            return False
    return row["outcome"] < len(OUTCOMES)


def read_chunk(path: Path, campaign: Campaign, span: range) -> list | None:
    """The chunk's rows if the file holds this chunk of this campaign whole; else None."""
    try:
        data = json.loads(path.read_bytes())
        rows = data["rows"]
        ok = (data["digest"] == campaign.digest and data["start"] == span.start and isinstance(rows, list)
              and len(rows) == len(span) and all(_row_ok(r) for r in rows))
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        return None
    return rows if ok else None


def _header(campaign: Campaign, cfg: Config, rom_path: str | None) -> dict:
    from ..roms import DEFAULT_ROM

    return {"campaign": campaign.to_dict(), "code_version": code_version(), "model_hash": cfg.digest(),
            "rom": str(DEFAULT_ROM if rom_path is None else rom_path),
            "versions": {p: version(p) for p in VERSIONED}}


def run_campaign(campaign: Campaign, cfg: Config, out_dir, workers: int = 1, scheduler: str | None = None,
                 rom_path: str | None = None, progress: bool = True, say=None) -> tuple[Path, int]:
    """Every landing of the campaign not yet in out_dir, then the table; returns the table's path and
    the number of landings flown in this call."""
    say = say or (lambda msg: print(msg, file=sys.stderr))
    if workers < 1:
        raise ConfigError(f"--workers {workers}: give 1 or more")
    out = Path(out_dir)
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    head = _header(campaign, cfg, rom_path)
    try:
        old = json.loads((out / CAMPAIGN_FILE).read_text())
    except FileNotFoundError:
        old = None
    except (OSError, ValueError) as exc:
        raise DatasetError(f"{out / CAMPAIGN_FILE}: unreadable ({exc}); give a new --out directory") from None
    if old is not None:
        if old.get("campaign", {}).get("digest") != campaign.digest:
            raise ConfigError(f"{out} holds the results of another campaign ({old.get('campaign', {}).get('name')!r}); "
                              "give a new --out directory, or the same campaign")
        if old.get("model_hash") != head["model_hash"] or old.get("rom") != head["rom"]:
            raise ConfigError(f"{out} was made with another configuration or ROM artifact; give a new --out directory")
        if old.get("code_version") != head["code_version"]:
            say(f"campaign: {out} was started by code {old['code_version']}, continuing with {head['code_version']}")
        head = old
    else:
        write_json_atomic(out / CAMPAIGN_FILE, head)
    spans = chunks_of(campaign)
    rows: dict[int, list] = {}
    for k, span in enumerate(spans):
        path = chunk_path(out, k)
        if path.exists():
            got = read_chunk(path, campaign, span)
            if got is None:
                say(f"campaign: {path} is not a whole chunk of this campaign; running its landings again")
            else:
                rows[k] = got
    todo = [k for k in range(len(spans)) if k not in rows]
    from tqdm import tqdm

    bar = tqdm(total=campaign.landings, initial=sum(len(spans[k]) for k in rows), unit="landing", disable=not progress,
               file=sys.stderr, dynamic_ncols=True, desc=f"campaign {campaign.name}", smoothing=0.0)

    def record(k: int, got: list) -> None:
        write_json_atomic(chunk_path(out, k), {"digest": campaign.digest, "start": spans[k].start, "rows": got})
        rows[k] = got
        bar.update(len(got))

    args = (rom_path, campaign.controllers, campaign.settings["gate_range_m"])
    tasks = {k: [campaign.landing(i) for i in spans[k]] for k in todo}
    try:
        if scheduler:
            _run_dask(scheduler, cfg, tasks, args, record)
        elif todo:
            _run_local(workers, cfg, tasks, args, record)
    finally:
        bar.close()
    table = out / TABLE_FILE
    write_table(table, campaign, head, [r for k in range(len(spans)) for r in rows[k]])
    return table, sum(len(spans[k]) for k in todo)


def _run_local(workers: int, cfg: Config, tasks: dict, args: tuple, record) -> None:
    if workers == 1:
        for k, conds in tasks.items():
            record(k, run_chunk(cfg, args[0], conds, *args[1:]))
        return
    pool = ProcessPoolExecutor(max_workers=workers)
    try:
        pending = {pool.submit(run_chunk, cfg, args[0], conds, *args[1:]): k for k, conds in tasks.items()}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                record(pending.pop(fut), fut.result())
    except BaseException:  # interrupted, or a worker failed: stop the workers now; the chunks written stay
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _run_dask(address: str, cfg: Config, tasks: dict, args: tuple, record) -> None:
    from dask.distributed import Client, as_completed

    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f"--scheduler {address}: cannot reach a Dask scheduler there ({exc})") from None
    try:
        futures = {client.submit(run_chunk, cfg, args[0], conds, *args[1:], key=f"tailhook-campaign-{k}", pure=False): k
                   for k, conds in tasks.items()}
        for fut in as_completed(futures):
            record(futures[fut], fut.result())
    finally:
        client.close()


CONDITION_COLUMNS = (*LIMITS, "controller", "environment_seed")


def write_table(path: Path, campaign: Campaign, head: dict, rows: list) -> None:
    """The campaign's table (HDF5, atomically): per landing its conditions (CONDITION_COLUMNS;
    `controller` an index into the attribute `controllers`) and RESULTS (`outcome` an index into
    `outcomes`), with the campaign, its seed, the code and the package versions as attributes, and
    `errors`: {landing index: why it failed}."""
    n = campaign.landings
    cond = {k: np.full(n, np.nan) for k in LIMITS}
    for k, v in campaign.draws.items():
        if k != "controller":
            cond[k] = np.asarray(v, float)

    def build(fh):
        fh.attrs.update(schema=TABLE_SCHEMA, campaign=json.dumps(head["campaign"], sort_keys=True),
                        name=campaign.name, seed=campaign.seed, digest=campaign.digest,
                        code_version=head["code_version"], model_hash=head["model_hash"], rom=head["rom"],
                        versions=json.dumps(head["versions"], sort_keys=True),
                        outcomes=json.dumps(OUTCOMES), controllers=json.dumps(list(campaign.controllers)),
                        errors=json.dumps({str(i): row["error"] for i, row in enumerate(rows) if row["error"]}))
        g = fh.create_group("conditions")
        for k, v in cond.items():
            g.create_dataset(k, data=v)
        g.create_dataset("controller", data=np.asarray(campaign.draws["controller"], np.int64))
        g.create_dataset("environment_seed", data=campaign.environment_seeds)
        r = fh.create_group("results")
        for k, unit in RESULTS.items():
            kind = np.int64 if k in INTEGER_RESULTS else float
            d = r.create_dataset(k, data=np.array([row[k] for row in rows], dtype=kind))
            d.attrs["meaning"] = unit

    write_bytes_atomic(path, h5_image(build))


TEXT_ATTRS = ("schema", "name", "digest", "code_version", "model_hash", "rom")
JSON_ATTRS = {"campaign": dict, "versions": dict, "outcomes": list, "controllers": list, "errors": dict}


def _table_errors(attrs: dict, data: dict) -> list[str]:
    """What is wrong with a table read back (empty: nothing)."""
    bad = [f"attribute {k!r} missing or not text" for k in TEXT_ATTRS if not isinstance(attrs.get(k), str)]
    if not isinstance(attrs.get("seed"), (int, np.integer)):
        bad.append("attribute 'seed' missing or not an integer")
    for k, kind in JSON_ATTRS.items():
        try:
            attrs[k] = json.loads(attrs[k])
        except (KeyError, TypeError, ValueError, RecursionError):
            bad.append(f"attribute {k!r} missing or not JSON")
            continue
        if not isinstance(attrs[k], kind):
            bad.append(f"attribute {k!r} is not a JSON {kind.__name__}")
    if bad:
        return bad
    if attrs["outcomes"] != list(OUTCOMES):
        bad.append(f"outcomes {attrs['outcomes']!r}; this version reads {list(OUTCOMES)}")
    names = attrs["controllers"]
    if not names or not all(isinstance(c, str) for c in names):
        bad.append("attribute 'controllers' must be a non-empty list of names")
    if not all(isinstance(k, str) and k.isdigit() and isinstance(v, str) for k, v in attrs["errors"].items()):
        bad.append("attribute 'errors' must map landing indices to messages")
    want = {"conditions": set(CONDITION_COLUMNS), "results": set(RESULTS)}
    for group, cols in data.items():
        if set(cols) != want[group]:
            bad.append(f"/{group} holds {sorted(cols)}; expected {sorted(want[group])}")
    if bad:
        return bad
    columns = [(g, k, v) for g, cols in data.items() for k, v in cols.items()]
    n = {v.shape for _, _, v in columns}
    if len(n) != 1 or len(next(iter(n))) != 1:
        return [f"columns of unequal length or not 1-D: {sorted(n)}"]
    for g, k, v in columns:
        integer = k in INTEGER_RESULTS or k in ("controller", "environment_seed")
        if v.dtype.kind not in ("iu" if integer else "iuf"):
            bad.append(f"/{g}/{k}: {v.dtype} values; expected {'integers' if integer else 'numbers'}")
    if bad:
        return bad
    outcome, controller = data["results"]["outcome"], data["conditions"]["controller"]
    if outcome.size and (outcome.min() < 0 or outcome.max() >= len(OUTCOMES)):
        bad.append(f"/results/outcome outside 0..{len(OUTCOMES) - 1}")
    if controller.size and (controller.min() < 0 or controller.max() >= len(names)):
        bad.append(f"/conditions/controller outside 0..{len(names) - 1} (the controllers attribute)")
    return bad


def read_table(path) -> dict:
    """A campaign table: {"attrs", "conditions": {name: array}, "results": {name: array}};
    DatasetError naming the file and what is wrong if it is not one."""
    import h5py

    from rom.hdf5_probe import require_readable

    path = Path(path)
    require_readable(path, DatasetError, "no campaign table here (tailhook campaign writes it when every landing is "
                     "done)", "not a readable HDF5 file (truncated or corrupt)")
    try:
        with h5py.File(path, "r") as fh:
            attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in fh.attrs.items()}
            if attrs.get("schema") != TABLE_SCHEMA:
                raise DatasetError(f"{path}: not a campaign table (schema {attrs.get('schema')!r}, expected "
                                   f"{TABLE_SCHEMA!r})")
            data = {}
            for g in ("conditions", "results"):
                if not isinstance(fh.get(g), h5py.Group):
                    raise DatasetError(f"{path}: no group /{g}: not a campaign table")
                data[g] = {k: np.asarray(fh[g][k][()]) for k in fh[g] if isinstance(fh[g][k], h5py.Dataset)}
    except (OSError, KeyError, TypeError, ValueError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: not a readable campaign table ({exc})") from None
    bad = _table_errors(attrs, data)
    if bad:
        raise DatasetError(f"{path}: not a campaign table this version reads: {'; '.join(bad)}")
    return {"attrs": attrs, **data}


def landings_per_min(table: dict) -> float:
    """Landings per minute of wall time if one process had flown them one after another."""
    return 60.0 * len(table["results"]["wall_s"]) / max(math.fsum(table["results"]["wall_s"]), 1e-9)
