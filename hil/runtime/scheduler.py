"""Frame pacing and timing: absolute deadlines on the monotonic clock, a hybrid wait (sleep until
spin_us before the deadline, then spin), per-frame compute time and wake-up lateness, overruns; and
the process settings a real-time loop wants (SCHED_FIFO priority, CPU pinning), each with a clear
message where the system does not allow it."""

from __future__ import annotations

import os
import time

import numpy as np


class FrameTimer:
    """Per-frame compute [ns] (wake-up to the end of the frame's work, less any wait for the
    controller's answer) and lateness [ns] (wake-up after the deadline), preallocated for `capacity` frames (older frames are overwritten)."""

    def __init__(self, capacity: int):
        self.compute = np.zeros(capacity, np.int64)
        self.lateness = np.zeros(capacity, np.int64)
        self.n = 0
        self.overruns = 0

    def record(self, compute_ns: int, lateness_ns: int, overran: bool) -> None:
        i = self.n % self.compute.size
        self.compute[i], self.lateness[i] = compute_ns, lateness_ns
        self.n += 1
        self.overruns += overran

    def window(self, last: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        m = min(self.n, self.compute.size)
        if last is not None:
            m = min(m, last)
        idx = (np.arange(self.n - m, self.n)) % self.compute.size
        return self.compute[idx], self.lateness[idx]

    def report(self, last: int | None = None) -> dict:
        c, lat = self.window(last)
        if c.size == 0:
            return {"frames": 0, "overruns": self.overruns}
        us = lambda a, q: float(np.percentile(a, q)) / 1e3  # noqa: E731
        return {"frames": int(c.size), "overruns": self.overruns,
                "lateness_us_p50": us(lat, 50), "lateness_us_p99": us(lat, 99), "lateness_us_max": float(lat.max()) / 1e3,
                "compute_us_mean": float(c.mean()) / 1e3, "compute_us_p50": us(c, 50), "compute_us_p99": us(c, 99),
                "compute_us_max": float(c.max()) / 1e3}


class Pacer:
    """Wakes at t0 + k period (absolute deadlines: lateness does not accumulate)."""

    def __init__(self, period_s: float, spin_us: float):
        self.period_ns = int(round(period_s * 1e9))
        self.spin_ns = int(spin_us * 1e3)
        self.t0 = time.monotonic_ns()

    def start(self) -> None:
        self.t0 = time.monotonic_ns()

    def deadline(self, k: int) -> int:
        return self.t0 + k * self.period_ns

    def wait(self, k: int) -> int:
        """Wait for frame k's deadline; returns the wake-up time [ns]."""
        target = self.deadline(k)
        now = time.monotonic_ns()
        sleep_ns = target - now - self.spin_ns
        if sleep_ns > 0:
            time.sleep(sleep_ns / 1e9)
        now = time.monotonic_ns()
        while now < target:
            now = time.monotonic_ns()
        return now


def empty_loop(period_s: float, spin_us: float, seconds: float) -> dict:
    """The pacer alone, no work in the frames: the platform's own wake-up lateness and overruns
    for a wait style (the floor under the loop's figures)."""
    pacer = Pacer(period_s, spin_us)
    n = int(round(seconds / period_s))
    timer = FrameTimer(n)
    pacer.start()
    for k in range(1, n + 1):
        wake = pacer.wait(k)
        late = wake - pacer.deadline(k)
        timer.record(0, late, late > pacer.period_ns)
    rep = timer.report()
    return {"spin_us": spin_us, "lateness_us_p99": rep["lateness_us_p99"], "lateness_us_max": rep["lateness_us_max"],
            "overrun_fraction": timer.overruns / n}


def apply_process_settings(priority: int | None, cpu: int | None) -> list[str]:
    """SCHED_FIFO at `priority` and pinning to `cpu`, where asked; returns the messages to show."""
    said = []
    if priority is not None:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            said.append(f"real-time priority: SCHED_FIFO {priority}")
        except PermissionError:
            said.append(f"real-time priority {priority} not allowed here (needs root, CAP_SYS_NICE or an rtprio limit "
                        "in /etc/security/limits.conf); running at normal priority")
        except (OSError, AttributeError) as exc:
            said.append(f"real-time priority {priority} not available ({exc}); running at normal priority")
    if cpu is not None:
        allowed = sorted(os.sched_getaffinity(0))
        if cpu not in allowed:
            said.append(f"CPU {cpu} is not one this process may use ({allowed}); not pinned")
        else:
            os.sched_setaffinity(0, {cpu})
            said.append(f"pinned to CPU {cpu}")
    return said
