"""`tailhook bench soak`: the HIL loop for a long time against the external reference controller
over Zenoh, the scenario flown again and again, watched from outside.

The loop runs in its own process (`tailhook hil --link zenoh --backend rom --repeat`), paced at its
1 kHz by default (`--lockstep`: as fast as the controller answers). This process samples the loop's
resident memory, open file descriptors and threads (psutil) every SAMPLE_S, and reads the timing
the loop publishes once a second on tailhook/<vehicle>/timing (compute and lateness percentiles of
that second, overruns so far). Per window (WINDOW_S, shorter for short soaks): frames, overruns,
compute p50 (median of the seconds') and p99 (worst second's), lateness p99, memory and descriptors
at its end, and the simulated against the wall time since the first report (drift).
"""

from __future__ import annotations

import json
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path

import psutil

from ..runtime.session import _reference_fc

WINDOW_S = 300.0
SAMPLE_S = 5.0
ROOT = Path(__file__).resolve().parents[2]


def _window_of(reports: list[dict], samples: list[dict], t0: float, t1: float, dt_s: float) -> dict:
    """One window's figures; the drift counts the frames reported after the first report (at wall 0)."""
    rep = [r for r in reports if t0 <= r["wall_s"] < t1]
    smp = [s for s in samples if t0 <= s["wall_s"] < t1]
    since_first = sum(r["frames"] for r in reports[1:] if r["wall_s"] < t1)
    frames = sum(r["frames"] for r in rep)
    last = rep[-1] if rep else None
    prev = [r for r in reports if r["wall_s"] < t0]
    return {
        "from_s": t0, "to_s": t1, "frames": frames,
        "overruns": (last["overruns"] - (prev[-1]["overruns"] if prev else 0)) if last else None,
        "compute_us_p50": statistics.median(r["compute_us_p50"] for r in rep) if rep else None,
        "compute_us_p99": max(r["compute_us_p99"] for r in rep) if rep else None,
        "compute_us_max": max(r["compute_us_max"] for r in rep) if rep else None,
        "lateness_us_p99": max(r["lateness_us_p99"] for r in rep) if rep else None,
        "rss_mb": smp[-1]["rss_mb"] if smp else None, "fds": smp[-1]["fds"] if smp else None,
        "threads": smp[-1]["threads"] if smp else None,
        "drift_ms": (last["wall_s"] - since_first * dt_s) * 1e3 if last else None,
    }


def run_soak(seconds: float, lockstep: bool = False, hil_file: str | None = None, say=print) -> dict:
    """The soak for `seconds` of wall time; the figures per window and overall."""
    import zenoh

    from ..config import load_hil_settings

    settings = load_hil_settings(hil_file)
    window = WINDOW_S if seconds >= 3 * WINDOW_S else seconds / 3.0
    fc = _reference_fc("zenoh", hil_file, max_s=seconds + 300.0)
    cmd = [sys.executable, "-m", "hil.cli", "hil", "--link", "zenoh", "--backend", "rom", "--duration", str(seconds),
           "--repeat", "--json"] + (["--lockstep"] if lockstep else []) + (["--hil-file", hil_file] if hil_file else [])
    sim = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps([e.replace("0.0.0.0", "127.0.0.1")
                                                       for e in settings["zenoh"]["listen"]]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)
    timing = session.declare_subscriber(f"tailhook/{settings['vehicle']}/timing", zenoh.handlers.FifoChannel(4096))
    reports, samples = [], []
    proc = psutil.Process(sim.pid)
    wall0 = None
    next_sample = 0.0
    try:
        while sim.poll() is None:
            while (s := timing.try_recv()) is not None:
                r = json.loads(s.payload.to_bytes())
                now = time.monotonic()
                wall0 = now if wall0 is None else wall0
                if "frames" in r and r["frames"] > 0:
                    reports.append(dict(r, wall_s=now - wall0))
            now = time.monotonic()
            if wall0 is not None and now - wall0 >= next_sample:
                with proc.oneshot():
                    samples.append({"wall_s": now - wall0, "rss_mb": proc.memory_info().rss / 2**20,
                                    "fds": proc.num_fds(), "threads": proc.num_threads()})
                if len(samples) % max(1, int(60 / SAMPLE_S)) == 1:
                    say(f"soak: {samples[-1]['wall_s']:.0f} s of {seconds:g}, rss {samples[-1]['rss_mb']:.0f} MB, "
                        f"{samples[-1]['fds']} fds")
                next_sample += SAMPLE_S
            time.sleep(0.05)
        summary = json.loads(sim.stdout.read().strip().splitlines()[-1])
    finally:
        if sim.poll() is None:
            sim.kill()
        fc.terminate()
        fc.wait(10)
        session.close()
    dt_s = 1.0 / summary["rate_hz"]
    n = max(1, int(round((reports[-1]["wall_s"] if reports else 0.0) / window)))
    windows = [_window_of(reports, samples, i * window, (i + 1) * window if i < n - 1 else math.inf, dt_s)
               for i in range(n)]
    windows[-1]["to_s"] = reports[-1]["wall_s"] if reports else None
    rss = [s["rss_mb"] for s in samples]
    return {"benchmark": "soak", "seconds": seconds, "lockstep": lockstep, "window_s": window, "windows": windows,
            "rss_mb_start": rss[0] if rss else None, "rss_mb_end": rss[-1] if rss else None,
            "rss_growth_mb": (rss[-1] - rss[min(len(rss) - 1, 1)]) if rss else None,
            "fds_start": samples[0]["fds"] if samples else None, "fds_end": samples[-1]["fds"] if samples else None,
            "overruns": summary["timing"]["overruns"], "frames": sum(r["frames"] for r in reports), "runs": summary["runs"],
            "drift_ms_end": summary["timing"].get("drift_ms"), "outcome": summary["outcome"],
            "compute_us_p50": summary["timing"].get("compute_us_p50"),
            "compute_us_p99": summary["timing"].get("compute_us_p99")}
