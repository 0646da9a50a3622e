"""The HIL loop: the plant at a fixed rate against the wall clock (or in lockstep with the flight
controller), sensors and link exchanges at divisors of the physics rate, failsafes.

Per physics frame k: sensors due are sampled (at the link's sensor_phase, in frames after the
link frames), the link sends what is due, on link frames the controls are read (in lockstep:
awaited for this frame), the failsafe judges their age, the plant steps, and the loop waits for
the next deadline. Stale controls (older than controls_max_age_s)
are held or replaced by trim, as configured, with an event and a count; a non-finite plant state
ends the run with an error and a dump of the last frames; SIGINT and SIGTERM end it cleanly.
"""

from __future__ import annotations

import gc
import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .plant import ENDED, N_TRUTH, TRUTH_CHANNELS, HilPlant, warm_up
from .scheduler import FrameTimer, Pacer, apply_process_settings
from .sensors import N_GPS, N_IMU, build_sensors, gps_sample, imu_sample


@dataclass
class HilOptions:
    lockstep: bool = False
    rate_hz: float = 1000.0
    duration_s: float | None = None     # stop after this much simulated time (None: the scenario's end)
    priority: int | None = None
    cpu: int | None = None
    dump_path: str = "hil_dump.npz"
    quiet: bool = False
    repeat: bool = False                # fly the scenario again when it ends, until duration_s (benchmarks)


RESEND_S = 0.1  # waiting for an answer, the frame is sent again this often
WARN_EVENTS = ("controls stale", "lockstep lost", "no controller", "overrun", "diverged", "bolter", "time limit",
               "envelope")


class _Stop:
    def __init__(self):
        self.signal = None

    def __call__(self, signum, _frame):
        self.signal = signal.Signals(signum).name


def _write_dump(path: str, ring: np.ndarray, n: int) -> str:
    """The last frames' truth, oldest first, written atomically (temporary file, then rename)."""
    m = min(n, ring.shape[0])
    rows = ring[(np.arange(n - m, n)) % ring.shape[0]]
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, truth=rows, channels=np.array(TRUTH_CHANNELS))
    os.replace(tmp, p)
    return str(p)


def run_hil(cfg, settings: dict, link, rom, opts: HilOptions, say=print, view=None) -> dict:
    """Run the scenario against `link` (hil/links: send, receive, timing, event, counters, close);
    view: a hil.view.live.LiveView that stages every frame and gets every event, or None."""
    warm_up(cfg, rom)
    plant = HilPlant(cfg, rom)
    # Repeats fly fresh plants built now, before the clock starts (a build takes milliseconds).
    spares = [HilPlant(cfg, rom) for _ in range(int(opts.duration_s // 20.0) + 1)] if opts.repeat and opts.duration_s else []
    if abs(opts.rate_hz * plant.dt - 1.0) > 1e-9:
        raise ValueError(f"--rate {opts.rate_hz:g} Hz: the physics step is {plant.dt:g} s "
                         f"(scenario.toml approach.dt_s), so the rate must be {1.0 / plant.dt:g} Hz")
    r, sch, fs = settings["rates"], settings["scheduler"], settings["failsafe"]
    sensor_div, gps_div, state_div, link_div, timing_div = (r["sensor_divisor"], r["gps_divisor"], r["state_divisor"],
                                                            r["link_divisor"], r["timing_divisor"])
    sm, rng = build_sensors(settings, plant.sim.model.airframe.density)
    imu, gps = np.zeros(N_IMU), np.zeros(N_GPS)
    imu_sample(sm, plant.truth, rng, imu)
    gps_sample(sm, plant.truth, rng, gps)
    max_age_ns = int(fs["controls_max_age_s"] * 1e9)
    neutral = plant.trim_cmd.copy()
    cmd = neutral.copy()
    n_max = int(round(opts.duration_s / plant.dt)) if opts.duration_s is not None else 10**9
    timer = FrameTimer(min(n_max, 4_000_000) if opts.duration_s is not None else 4_000_000)
    ring = np.zeros((fs["dump_frames"], N_TRUTH))
    pacer = Pacer(plant.dt, sch["spin_us"])
    stop = _Stop()
    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    notes = apply_process_settings(opts.priority, opts.cpu)
    for m in notes:
        say(m)
    if view is not None:
        view.lossless = opts.lockstep  # lockstep is not real time: the view waits for its logger, loses nothing
    def event(t_s: float, name: str, detail: str = "") -> None:
        link.event(t_s, name, detail)
        if view is not None:
            view.event(t_s, f"{name} {detail}".rstrip(), "WARN" if name in WARN_EVENTS else "INFO")

    stale = {"count": 0, "frames": 0, "now": False}
    lockstep_lost = False
    startup_s = 0.0
    runs = 1
    events_sent = 0
    overran_halt = False
    k = 0
    wall0 = time.perf_counter()
    try:
        gc.collect()
        gc.freeze()
        gc.disable()
        pacer.start()
        while k < n_max and stop.signal is None:
            if plant.phase == ENDED:
                if not spares:
                    break
                event(plant.t_s, "scenario restarted", plant.outcome or "")
                plant, events_sent = spares.pop(), 0
                runs += 1
            if not opts.lockstep and k > 0:
                wake = pacer.wait(k)
            else:
                wake = time.monotonic_ns()
            deadline = pacer.deadline(k)
            j = k - link.sensor_phase
            imu_due = j % sensor_div == 0
            if imu_due:
                imu_sample(sm, plant.truth, rng, imu)
            gps_due = j % gps_div == 0
            if gps_due:
                gps_sample(sm, plant.truth, rng, gps)
            link_due = k % link_div == 0
            waited_ns = 0
            link.send(k, plant, imu if imu_due else None, gps if gps_due else None, j % state_div == 0,
                      link_due)
            if link_due:
                timeout = sch["startup_timeout_s"] if k == 0 else sch["lockstep_timeout_s"]
                wait = opts.lockstep or k == 0
                t_wait = time.monotonic_ns()
                got = link.receive(k, wait, min(timeout, RESEND_S) if wait else 0.0)
                waited = RESEND_S
                while wait and got is None and waited < timeout and stop.signal is None:
                    # Nothing yet (the controller is starting, or a message was lost): send the frame again.
                    link.send(k, plant, imu if imu_due else None, gps if gps_due else None, False, True)
                    got = link.receive(k, True, min(RESEND_S, timeout - waited))
                    waited += RESEND_S
                waited_ns = time.monotonic_ns() - t_wait
                if k == 0:  # the clock starts once the controller has answered the first frame
                    startup_s = time.perf_counter() - wall0
                    wall0 = time.perf_counter()
                    pacer.start()
                if (opts.lockstep or k == 0) and got is None:
                    lockstep_lost = True
                    event(plant.t_s, "lockstep lost" if k > 0 else "no controller",
                               f"no controls for frame {k} within {timeout:g} s")
                    break
                fresh = got is not None and (opts.lockstep or time.monotonic_ns() - got[1] <= max_age_ns)
                if fresh:
                    cmd[:] = got[0]
                    if stale["now"]:
                        stale["now"] = False
                        event(plant.t_s, "controls restored")
                else:
                    if not stale["now"] and (got is not None or k > 0):
                        stale["now"] = True
                        stale["count"] += 1
                        event(plant.t_s, "controls stale", f"{fs['on_stale']} (older than {fs['controls_max_age_s']:g} s)")
                    if fs["on_stale"] == "neutral" or got is None:
                        cmd[:] = neutral
            if stale["now"]:
                stale["frames"] += 1
            plant.step(cmd)
            ring[k % ring.shape[0]] = plant.truth
            if view is not None:
                view.stage(plant, cmd)
            while events_sent < len(plant.events):
                e = plant.events[events_sent]
                event(float(e.t_s), e.name, e.detail)
                if not opts.quiet:
                    say(f"t = {float(e.t_s):8.3f} s  {e.name} {e.detail}".rstrip())
                events_sent += 1
            done = time.monotonic_ns()
            overran = not opts.lockstep and k > 0 and done > deadline + pacer.period_ns
            late_ns = max(0, wake - deadline) if not opts.lockstep else 0
            timer.record(done - wake - waited_ns, late_ns, overran)
            if view is not None:
                view.timing[0], view.timing[1] = (done - wake - waited_ns) / 1e3, late_ns / 1e3
            if k % timing_div == 0 and k > 0:
                link.timing(dict(timer.report(timing_div), t_s=plant.t_s))
            if overran and sch["overrun_policy"] == "halt":
                overran_halt = True
                event(plant.t_s, "overrun", f"frame {k} took {(done - wake) / 1e3:.0f} us; halting")
                k += 1
                break
            k += 1
    finally:
        gc.enable()
        gc.unfreeze()
        for s, h in old.items():
            signal.signal(s, h)
    wall = time.perf_counter() - wall0
    drift_ms = ((time.monotonic_ns() - pacer.t0) / 1e6 - k * plant.dt * 1e3) if not opts.lockstep and k > 0 else None
    summary = plant.summary()
    summary.update(link=link.name, lockstep=opts.lockstep, rate_hz=opts.rate_hz, sim_s=k * plant.dt, wall_s=wall,
                   realtime_factor=k * plant.dt / wall if wall > 0 else None, runs=runs,
                   timing=dict(timer.report(), overrun_fraction=timer.overruns / max(k, 1), drift_ms=drift_ms),
                   startup_wait_s=startup_s, link_counters=link.counters(), stale_controls={"episodes": stale["count"], "frames": stale["frames"]},
                   process=notes)
    if stop.signal is not None:
        summary["outcome"] = f"interrupted ({stop.signal})"
    elif lockstep_lost:
        summary["outcome"] = "lockstep lost" if k > 0 else "no controller"
    elif overran_halt:
        summary["outcome"] = "overrun"
    elif plant.outcome is None:
        summary["outcome"] = "duration reached"
    if plant.outcome == "diverged":
        summary["dump"] = _write_dump(opts.dump_path, ring, k)
    if view is not None:
        summary["view"] = view.counters()
    event(plant.t_s, "run ended", summary["outcome"])
    return summary
