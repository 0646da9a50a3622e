"""An HDF5 file read first by a child process, under a deadline, before this process opens it.

libhdf5 loops forever or dies on some corrupt files (fuzzing found an 8 KB run file whose attribute
read never returns: tests/data/hdf5_hangs.h5), inside C code that no Python signal interrupts. So
the loaders (rom.dataset.verify_run, rom.artifact.load_artifact) hand the path to a long-lived
child first: it opens the file, walks every group, reads every attribute, and reads every dataset
whose declared size is at most MAX_DATASET_BYTES, and answers. A child that does not answer within
the deadline is killed (and a new one started for the next file); one that dies is reported. Either
way the file is refused with the reason, and the caller's process is never the one that hangs.
"""

from __future__ import annotations

import atexit
import select
import subprocess
import sys
import threading
from pathlib import Path

TIMEOUT_S = 20.0
MAX_DATASET_BYTES = 2 << 30  # a dataset declaring more is refused before it is read

_CHILD = r"""
import sys
import h5py
limit = int(sys.argv[1])
def walk(fh):
    for _ in fh.attrs.items():
        pass
    def visit(name, obj):
        for _ in obj.attrs.items():
            pass
        if isinstance(obj, h5py.Dataset):
            n = obj.size * obj.dtype.itemsize
            if n > limit:
                raise ValueError(f"dataset /{name} declares {n} bytes; at most {limit}")
            obj[()]
    fh.visititems(visit)
for line in sys.stdin:
    try:
        with h5py.File(line.rstrip("\n"), "r") as fh:
            walk(fh)
        answer = "ok"
    except Exception as exc:
        answer = "error " + " ".join(f"{type(exc).__name__}: {exc}".split())[:400]
    sys.stdout.write(answer + "\n")
    sys.stdout.flush()
"""


class Hdf5Probe:
    """The child that reads files first; check(path) -> None (read whole) or the reason it could not."""

    def __init__(self, timeout_s: float = TIMEOUT_S):
        self.timeout_s = timeout_s
        self._proc: subprocess.Popen | None = None
        self._lock = threading.Lock()

    def _start(self) -> subprocess.Popen:
        return subprocess.Popen([sys.executable, "-c", _CHILD, str(MAX_DATASET_BYTES)], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, bufsize=1)

    def check(self, path: Path) -> str | None:
        path = Path(path).resolve()
        if "\n" in str(path):
            return "a path with a line break"
        with self._lock:
            if self._proc is None or self._proc.poll() is not None:
                self._proc = self._start()
            proc = self._proc
            try:
                proc.stdin.write(f"{path}\n")
                proc.stdin.flush()
                ready, _, _ = select.select([proc.stdout], [], [], self.timeout_s)
                line = proc.stdout.readline() if ready else ""
            except (BrokenPipeError, OSError):
                self.close_locked()
                return "the HDF5 reader process could not be started"
            except BaseException:  # interrupted while the child reads: its answer must not go to the next file
                self.close_locked()
                raise
            if not line:
                code = proc.poll()
                self.close_locked()
                if code is None or not ready:
                    return f"libhdf5 did not finish reading it in {self.timeout_s:g} s (a corrupt or hostile file)"
                return f"libhdf5 died reading it (exit {code}: a corrupt or hostile file)"
            line = line.rstrip("\n")
            return None if line == "ok" else line.removeprefix("error ")

    def close_locked(self) -> None:
        if self._proc is not None:
            self._proc.kill()
            self._proc.wait()
            self._proc = None

    def close(self) -> None:
        with self._lock:
            self.close_locked()


PROBE = Hdf5Probe()  # the process's probe (its timeout_s may be set lower, as the fuzzer does)
atexit.register(PROBE.close)


def probe(path: Path) -> str | None:
    """The shared probe's answer for path: None when libhdf5 reads it whole, else why not."""
    return PROBE.check(path)


def require_readable(path: Path, error: type, missing: str, unreadable: str) -> None:
    """Before reading an HDF5 file: error(f"{path}: {missing}") if there is no file at path,
    error(f"{path}: {unreadable}: <why>") if libhdf5 does not read it whole (the probe's answer)."""
    if not Path(path).is_file():
        raise error(f"{path}: {missing}")
    why = probe(path)
    if why is not None:
        raise error(f"{path}: {unreadable}: {why}")
