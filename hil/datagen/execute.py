"""Running a sweep into a dataset directory: local worker processes or a Dask cluster, resumable.

Workers run a case and write its run file themselves (atomically, rom/dataset.py); the client keeps
the manifest, updated after every finished run. A rerun of the same command checks what is there:
run files that verify are kept (and entered in the manifest if the client died before it could),
corrupt or truncated ones are reported and run again, failed runs stay failed unless
`retry_failed`, and only the rest are run. With a Dask cluster the workers must see --out (a shared
filesystem). A local worker process that dies (killed, out of memory) takes the pool down with it:
the runs it held are run again in new worker processes (a run whose worker dies WORKER_DEATHS_MAX
times is recorded failed). A file that cannot be written (a full disk) stops the sweep with an error
naming it; the runs not written stay pending, for the same command once there is space.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from rom.dataset import (MANIFEST_SCHEMA, DatasetError, DatasetWriteError, load_manifest, manifest_path, run_file,
                         verify_run, write_index, write_json_atomic, write_run)

from ..config import Config, ConfigError
from .cases import check_cases, run_case
from .sweep import Sweep

_SOURCE_DIRS = ("fullorder", "hil", "rom")
WORKER_DEATHS_MAX = 3  # a run held by a local worker process that died this many times is recorded failed


def code_version() -> str:
    """Package version + a hash of the library's source files (what made the data)."""
    try:
        v = version("tailhook")
    except PackageNotFoundError:
        v = "0+unknown"
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for d in _SOURCE_DIRS:
        for p in sorted((root / d).rglob("*.py")):
            h.update(p.relative_to(root).as_posix().encode())
            h.update(p.read_bytes())
    return f"{v}+src.{h.hexdigest()[:12]}"


def execute_case(cfg: Config, case: dict, settings: dict, out_dir: str, meta: dict) -> dict:
    """Worker side: run one case and write its file. Returns the manifest entry."""
    res = run_case(cfg, case, settings)
    entry = {"run_id": case["run_id"], "kind": case["kind"], "conditions": case["conditions"],
             "status": res["status"], "wall_s": res["wall_s"], "error": res.get("error"), "checksum": None,
             "worker": f"{os.uname().nodename}:{os.getpid()}"}
    if res["status"] == "done":
        rec = res["record"]
        attrs = {
            "run_id": case["run_id"], "kind": case["kind"], "sweep": meta["sweep"], "code_version": meta["code_version"],
            "model_hash": meta["model_hash"], "case_model_hash": rec["case_model_hash"],
            "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "summary": json.dumps(rec["summary"]), "parts": json.dumps(rec["parts"]),
            "segments": json.dumps(rec["segments"]), "wall_s": res["wall_s"],
        }
        entry["checksum"] = write_run(run_file(Path(out_dir), case["run_id"]), case["run_id"], attrs,
                                      case["conditions"], rec["arrays"], rec["links"])
        entry["outcome"] = rec["summary"]["outcome"]
        entry["energy_balance_error"] = rec["summary"]["energy_balance_error"]
    return entry


class Progress:
    """One status line on stderr: runs done, failed, rate, time left (tqdm)."""

    def __init__(self, total: int, done: int, enabled: bool):
        from tqdm import tqdm
        self.failed = 0
        self.bar = tqdm(total=total, initial=done, unit="run", disable=not enabled, file=sys.stderr,
                        dynamic_ncols=True, desc="datagen", smoothing=0.0)

    def update(self, failed: bool) -> None:
        self.failed += int(failed)
        self.bar.set_postfix_str(f"failed {self.failed}", refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def _new_manifest(sweep: Sweep, model_hash: str, code: str) -> dict:
    runs = {c["run_id"]: {"run_id": c["run_id"], "kind": c["kind"], "conditions": c["conditions"],
                          "status": "pending", "error": None, "checksum": None, "wall_s": None}
            for c in sweep.cases}
    return {"schema": MANIFEST_SCHEMA, "sweep": sweep.to_dict(), "model_hash": model_hash, "code_version": code,
            "ranges": {k: {c: list(v) for c, v in r.items()} for k, r in sweep.ranges.items()}, "runs": runs}


def _remove_dead_writes(out: Path) -> None:
    """The temporary run files of writers that died mid-write (a killed worker whose run went to
    another): call only while no writer of this sweep runs."""
    for tmp in (out / "runs").glob(".*.tmp"):
        tmp.unlink(missing_ok=True)


def _reconcile(out: Path, sweep: Sweep, man: dict, retry_failed: bool, say) -> list[dict]:
    """Bring the manifest in line with the run files; returns the cases still to run."""
    _remove_dead_writes(out)
    todo = []
    for case in sweep.cases:
        rid = case["run_id"]
        entry = man["runs"][rid]
        path = run_file(out, rid)
        if path.exists():
            try:
                checksum = verify_run(path, rid)
            except DatasetError as exc:
                say(f"datagen: {exc}; running {rid} again")
                path.unlink()
                entry.update(status="pending", checksum=None)
            else:
                if entry["status"] != "done":
                    entry.update(status="done", checksum=checksum, error=None)
                continue
        elif entry["status"] == "done":
            say(f"datagen: {path} is missing; running {rid} again")
            entry.update(status="pending", checksum=None)
        if entry["status"] == "failed" and not retry_failed:
            continue
        entry.update(status="pending", error=None)
        todo.append(case)
    return todo


def run_sweep(sweep: Sweep, cfg: Config, out_dir: str | Path, workers: int = 1, scheduler: str | None = None,
              retry_failed: bool = False, progress: bool = True, say=None) -> dict:
    """Run every case of the sweep not yet in out_dir; returns the final manifest."""
    say = say or (lambda msg: print(msg, file=sys.stderr))
    check_cases(cfg, sweep.cases)
    out = Path(out_dir)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    model_hash, code = cfg.digest(), code_version()
    man = load_manifest(out)
    if man is None:
        man = _new_manifest(sweep, model_hash, code)
    else:
        if man["sweep"]["digest"] != sweep.digest:
            raise ConfigError(f"{out} holds the dataset of another sweep ({man['sweep']['name']!r}, digest "
                              f"{man['sweep']['digest'][:12]}); give a new --out directory, or the same sweep")
        if man["model_hash"] != model_hash:
            raise ConfigError(f"{out} was made with another full-order model configuration (hash "
                              f"{man['model_hash'][:12]}, now {model_hash[:12]}); give a new --out directory")
        if man["code_version"] != code:
            say(f"datagen: {out} was started by code {man['code_version']}, continuing with {code}")
    todo = _reconcile(out, sweep, man, retry_failed, say)
    write_json_atomic(manifest_path(out), man)
    meta = {"sweep": sweep.name, "code_version": code, "model_hash": model_hash}
    done0 = sum(r["status"] in ("done", "failed") for r in man["runs"].values())
    bar = Progress(len(man["runs"]), done0, progress)

    def record(entry: dict) -> None:
        man["runs"][entry["run_id"]].update(entry)
        write_json_atomic(manifest_path(out), man)
        bar.update(entry["status"] == "failed")
        if entry["status"] == "failed":
            bar.bar.write(f"datagen: {entry['run_id']} failed: {entry['error']}", file=sys.stderr)

    failing = False
    try:
        if todo:
            if scheduler:
                _run_dask(scheduler, cfg, todo, sweep.settings, str(out), meta, record)
            else:
                _run_local(workers, cfg, todo, sweep.settings, str(out), meta, record,
                           say=lambda msg: bar.bar.write(msg, file=sys.stderr))
            _remove_dead_writes(out)  # every run has its outcome: no writer is left
    except BaseException:
        failing = True
        raise
    finally:
        bar.close()
        try:
            write_index(out, [rid for rid, r in man["runs"].items() if r["status"] == "done"])
        except DatasetWriteError:
            if not failing:  # else the first error is the one to report (the index is made again on resume)
                raise
    return man


def _run_local(workers: int, cfg, todo, settings, out, meta, record, say=print) -> None:
    if workers < 1:
        raise ConfigError(f"--workers {workers}: give 1 or more")
    deaths: dict[str, int] = {}
    while todo:
        again = []  # the runs a worker process that died held: the pool is broken, they go to a new one
        pool = ProcessPoolExecutor(max_workers=workers)
        try:
            pending = {pool.submit(execute_case, cfg, case, settings, out, meta): case for case in todo}
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    case = pending.pop(fut)
                    if isinstance(fut.exception(), BrokenProcessPool):
                        deaths[case["run_id"]] = deaths.get(case["run_id"], 0) + 1
                        if deaths[case["run_id"]] < WORKER_DEATHS_MAX:
                            again.append(case)
                            continue
                    record(_entry_of(fut, case))
        except BaseException:  # interrupted: stop the workers now; a run they were writing is discarded whole
            for proc in list(getattr(pool, "_processes", {}).values()):
                proc.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
        if again:
            say(f"datagen: a worker process died; running {', '.join(c['run_id'] for c in again)} again in new "
                "worker processes")
        todo = again


def _entry_of(fut, case: dict) -> dict:
    try:
        return fut.result()
    except DatasetWriteError as exc:  # the disk's fault, not the run's: stop; the run stays pending
        raise DatasetWriteError(f"{exc}; the sweep stopped: make space and run the same command again (the runs "
                                "not written are run then)") from None
    except Exception as exc:  # the worker itself died or raised: the run is failed, the sweep goes on
        return {"run_id": case["run_id"], "kind": case["kind"], "conditions": case["conditions"],
                "status": "failed", "error": f"worker: {type(exc).__name__}: {exc}", "checksum": None, "wall_s": None}


def _run_dask(address: str, cfg, todo, settings, out, meta, record) -> None:
    from dask.distributed import Client, as_completed

    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f"--scheduler {address}: cannot reach a Dask scheduler there ({exc})") from None
    try:
        futures = {client.submit(execute_case, cfg, case, settings, out, meta, key=f"tailhook-{case['run_id']}",
                                 pure=False): case for case in todo}
        for fut in as_completed(futures):
            record(_entry_of(fut, futures[fut]))
            # Let the scheduler forget the run once it is recorded: a result held by a worker that then
            # dies is otherwise computed again, and the new run's file (its own time stamps) would no
            # longer match the checksum just recorded.
            fut.release()
    finally:
        client.close()
