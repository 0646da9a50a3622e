"""What every link shares: the inbox that takes controls from a link's receiving thread, checks
them in the loop's thread and counts what it rejects."""

from __future__ import annotations

import queue
import time
from collections import Counter

import numpy as np

from .payloads import PayloadError, decode_controls

INBOX_CAPACITY = 256  # messages waiting; more are dropped and counted (a flood cannot grow memory)


class ControlInbox:
    """Controls messages in, valid (frame, commands, wall ns) out. `push` may be called from any
    thread; the rest from the loop's."""

    def __init__(self, cmd_lo: np.ndarray, cmd_hi: np.ndarray, decode=None):
        self.lo, self.hi = np.asarray(cmd_lo, float), np.asarray(cmd_hi, float)
        self.decode = decode or (lambda raw: decode_controls(raw, self.lo, self.hi))
        self._q: queue.Queue = queue.Queue(maxsize=INBOX_CAPACITY)
        self.last: tuple[np.ndarray, int] | None = None
        self.last_frame = -1
        self.accepted = 0
        self.late = 0
        self.rejected: Counter = Counter()
        self.first_error: str | None = None

    def push(self, raw: bytes) -> None:
        try:
            self._q.put_nowait((raw, time.monotonic_ns()))
        except queue.Full:
            self.rejected["inbox full"] += 1

    def callback_zenoh(self, sample) -> None:
        self.push(sample.payload.to_bytes())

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

    def latest(self):
        """Drain what came; the newest valid (commands, wall ns), or None if none ever came."""
        while True:
            try:
                raw, stamp = self._q.get_nowait()
            except queue.Empty:
                return self.last
            self._take(raw, stamp)

    def wait_for_frame(self, k: int, timeout_s: float):
        """Lockstep: the controls answering frame k, waiting up to timeout_s; answers to earlier
        frames (a frame sent again is answered again) are skipped and counted late. None on timeout."""
        deadline = time.monotonic() + timeout_s
        if self.last_frame == k:
            return self.last
        while True:
            left = deadline - time.monotonic()
            if left <= 0.0:
                return None
            try:
                raw, stamp = self._q.get(timeout=left)
            except queue.Empty:
                return None
            frame = self._take(raw, stamp)
            if frame is None:
                continue
            if frame == k:
                return self.last
            if frame < k:  # well formed but old: an answer to a frame sent again, or one that came too late
                self.late += 1
            else:
                self.rejected["answers a frame not yet sent"] += 1

    def counters(self) -> dict:
        return {"accepted": self.accepted, "late": self.late, "rejected": dict(self.rejected),
                "first_error": self.first_error}
