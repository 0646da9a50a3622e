"""What every link shares: the inbox that takes controls from a link's receive buffer, checks them
in the loop's thread and counts what it rejects; and the base of the controllers that run in the
loop's own process (InProcessLink)."""

from __future__ import annotations

import os
import time
from collections import Counter
from typing import Callable

import numpy as np

from .payloads import PayloadError, decode_controls

INBOX_CAPACITY = 256  # messages a link buffers between drains: a flood cannot grow memory
# Lockstep waits by yielding the CPU between looks at the buffer, not by sleeping or blocking: on a
# virtual machine a sleeping vCPU halts and wakes up late (README, HIL runtime: the lockstep
# real-time factors before and after).
_yield = getattr(os, "sched_yield", lambda: time.sleep(0))


def poll_until(look: Callable[[], object], timeout_s: float):
    """The first result of look() that is not None (look takes what has come, without blocking),
    yielding the CPU between looks; None if timeout_s passes first."""
    deadline = time.monotonic() + timeout_s
    while True:
        got = look()
        if got is not None or time.monotonic() >= deadline:
            return got
        _yield()


class ControlInbox:
    """Controls messages in, valid (frame, commands, wall ns) out, all in the loop's thread.
    `poll()` returns the next buffered message (bytes) or None: a link's receive buffer that keeps
    the newest INBOX_CAPACITY messages, filled without the loop's interpreter lock (a receiving
    thread that took the lock could hold the loop up for milliseconds). A message's wall time is
    when the loop took it."""

    def __init__(self, cmd_lo: np.ndarray, cmd_hi: np.ndarray, poll: Callable[[], bytes | None], decode=None):
        self.lo, self.hi = np.asarray(cmd_lo, float), np.asarray(cmd_hi, float)
        self.decode = decode or (lambda raw: decode_controls(raw, self.lo, self.hi))
        self.poll = poll
        self.last: tuple[np.ndarray, int] | None = None
        self.last_frame = -1
        self.accepted = 0
        self.late = 0
        self.rejected: Counter = Counter()
        self.first_error: str | None = None

    def _take(self, raw: bytes, stamp: int):
        try:
            frame, cmd = self.decode(raw)
        except PayloadError as exc:
            reason = str(exc).split(";")[0]
            self.rejected[reason] += 1
            if self.first_error is None:
                self.first_error = str(exc)
            return None
        self.accepted += 1
        self.last, self.last_frame = (cmd, stamp), frame
        return frame

    def _drain(self, want: int = -1):
        """Take every buffered message; returns the commands answering frame `want` if one came."""
        found = None
        taken = 0
        while True:
            raw = self.poll()
            if raw is None:
                break
            taken += 1
            frame = self._take(raw, time.monotonic_ns())
            if frame is None or want < 0:
                continue
            if frame == want:
                found = self.last
            elif frame < want:  # well formed but old: an answer to a frame sent again, or one that came too late
                self.late += 1
            else:
                self.rejected["answers a frame not yet sent"] += 1
        if taken >= INBOX_CAPACITY:  # the buffer was full: older messages may have been dropped
            self.rejected["inbox full"] += 1
        return found

    def latest(self):
        """Drain what came; the newest valid (commands, wall ns), or None if none ever came."""
        self._drain()
        return self.last

    def wait_for_frame(self, k: int, timeout_s: float):
        """Lockstep: the controls answering frame k, waiting up to timeout_s; answers to earlier
        frames (a frame sent again is answered again) are skipped and counted late. None on timeout."""
        if self.last_frame == k:
            return self.last
        return poll_until(lambda: self._drain(k), timeout_s)

    def counters(self) -> dict:
        return {"accepted": self.accepted, "late": self.late, "rejected": dict(self.rejected),
                "first_error": self.first_error}


class InProcessLink:
    """A controller in the loop's process (the built-in law, the pilot): its commands `cmd` are
    ready as soon as `send` has run, and there is no peer to tell about timing or events."""
    sensor_phase = 0
    cmd: np.ndarray

    def receive(self, k, lockstep, timeout_s):
        return self.cmd, time.monotonic_ns()

    def timing(self, report) -> None:
        pass

    def event(self, t_s, name, detail="") -> None:
        pass

    def close(self) -> None:
        pass
