"""The HIL loop's live recorder: the loop stages each frame into a shared-memory ring (one compiled
call, no rerun call, no allocation), and a separate logger process turns what is new every
FLUSH_S into view tracks and sends them to the recording's sinks -- so logging never takes the
loop's core or its interpreter lock.

Each staged row: the frame's time, the aircraft's pose in the landing-area frame (z down), the
phase, the plant's TRUTH, the commands, the ground ROMs' diagnostics (zero while airborne), the
previous frame's compute and lateness [us], and the arresting gear's cables (rom.runtime.
arresting_gear_line) (a block that does not apply to the phase is left as it was: the logger reads
the observation only airborne, the diagnostics and the cables only in the trap). A
logger that falls more than the ring behind drops the oldest rows and says so in the event log, in
real time; in lockstep (`lossless`) the loop waits for it instead, so that no frame is lost."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import queue
import signal
import tempfile
import time
from multiprocessing import shared_memory
from pathlib import Path

import numpy as np
from numba import njit
from scipy.spatial.transform import Rotation

from fullorder.arrest import GEAR_NAMES, GRAVITY_MPS2
from rom.handle import new_handle
from rom.runtime import DIAG, DIAGNOSTICS, arresting_gear_line, new_ground_state

from ..control.interface import (N_CMD, N_OBS, OBS_AIM_HEIGHT, OBS_ALPHA, OBS_CLIMB_RATE, OBS_HOOK_HEIGHT,
                                 OBS_LATERAL, OBS_RANGE, OBS_RANGE_RATE)
from ..frames import dcm_to_quat, quat_to_dcm
from ..runtime.plant import N_TRUTH, TRAP, TRUTH
from .recording import Recording, ViewError, ViewOptions
from .scene import Scene
from .tracks import DEG, Tracks, cue_series

FLUSH_S = 0.25          # the logger sends what is new this often, or when a quarter of the ring is new
POLL_S = 0.02           # (which it looks at this often: lockstep runs many times faster than real time)
RING_S = 8.0            # the ring holds this much simulated time at the physics rate
C_T, C_POS, C_QUAT, C_PHASE, C_TRUTH = 0, 1, 4, 8, 9
C_CMD = C_TRUTH + N_TRUTH
C_DIAG = C_CMD + N_CMD
C_OBS = C_DIAG + len(DIAGNOSTICS)
C_TIMING = C_OBS + N_OBS
C_LINE = C_TIMING + 2
# The shared control block (int64): frames staged, frames sent, frames dropped; the loop's stop
# request and the logger's ready flag (plain memory: no lock or semaphore a killed process could hold).
K_STAGED, K_SENT, K_DROPPED, K_STOP, K_READY = range(5)
_Q = TRUTH["qw"]


@njit(cache=True, inline="always")
def _put(ring, count, truth, cmd, timing, phase):
    row = ring[count[K_STAGED] % ring.shape[0]]
    row[C_T] = truth[0]
    row[C_PHASE] = phase
    for j in range(truth.shape[0]):
        row[C_TRUTH + j] = truth[j]
    for j in range(cmd.shape[0]):
        row[C_CMD + j] = cmd[j]
    row[C_TIMING], row[C_TIMING + 1] = timing[0], timing[1]
    return row


@njit(cache=True, inline="always")
def _ship_point(ship_dcm, ship_pos, truth, ramp, i):
    """Coordinate i of the CG (truth's NED position) in the ship frame from the ramp."""
    return (ship_dcm[0, i] * (truth[1] - ship_pos[0]) + ship_dcm[1, i] * (truth[2] - ship_pos[1])
            + ship_dcm[2, i] * (truth[3] - ship_pos[2]) - ramp[i])


@njit(cache=True)
def stage_airborne(h):
    """Stage an airborne frame: the NED truth turned into the moving deck's landing-area frame.
    h.model: (ring, count, truth, cmd, timing, obs, ship_pos, ship_dcm (ship -> NED), ramp (ship
    frame), angled [rad], three 3x3 scratch matrices); h.state: unused."""
    ring, count, truth, cmd, timing, obs, ship_pos, ship_dcm, ramp, angled, r_bn, r_sl, r_bl = h.model
    row = _put(ring, count, truth, cmd, timing, 0.0)
    for j in range(obs.shape[0]):
        row[C_OBS + j] = obs[j]
    ca, sa = math.cos(angled), math.sin(angled)
    # landing-area frame <- ship frame: Rz(angled)^T, after the ramp offset
    r_sl[0, 0], r_sl[0, 1], r_sl[1, 0], r_sl[1, 1], r_sl[2, 2] = ca, sa, -sa, ca, 1.0
    quat_to_dcm(truth, _Q, r_bn)
    x, y, z = _ship_point(ship_dcm, ship_pos, truth, ramp, 0), _ship_point(ship_dcm, ship_pos, truth, ramp, 1), \
        _ship_point(ship_dcm, ship_pos, truth, ramp, 2)
    row[C_POS], row[C_POS + 1], row[C_POS + 2] = ca * x + sa * y, -sa * x + ca * y, z
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += ship_dcm[k, i] * r_bn[k, j]  # ship <- body
            r_bl[i, j] = acc
    for j in range(3):
        a0, a1 = r_bl[0, j], r_bl[1, j]
        r_bl[0, j], r_bl[1, j] = ca * a0 + sa * a1, -sa * a0 + ca * a1
    dcm_to_quat(r_bl, row[C_QUAT:C_QUAT + 4])
    count[K_STAGED] += 1
    return count[K_STAGED] - count[K_SENT]


@njit(cache=True)
def stage_trap(h):
    """Stage a trap frame. h.model: (ring, count, truth, cmd, timing, obs (unused: it stops at the
    threshold), x13 (the trap's airframe state in the landing-area frame), diag (the ground ROMs'
    diagnostics), the arresting gear's model and state); h.state: unused."""
    ring, count, truth, cmd, timing, obs, x13, diag, gear_m, gear_s = h.model
    row = _put(ring, count, truth, cmd, timing, 1.0)
    for i in range(3):
        row[C_POS + i] = x13[i]
    for i in range(4):
        row[C_QUAT + i] = x13[6 + i]
    for j in range(diag.shape[0]):
        row[C_DIAG + j] = diag[j]
    arresting_gear_line(gear_m, gear_s, row[C_LINE:])
    count[K_STAGED] += 1
    return count[K_STAGED] - count[K_SENT]


def rows_to_tracks(rows: np.ndarray, scene: Scene) -> Tracks:
    """Staged rows of one phase as view tracks."""
    t = rows[:, C_T]
    n = len(t)
    tv = lambda k: rows[:, C_TRUTH + TRUTH[k]]  # noqa: E731
    dg = lambda k: rows[:, C_DIAG + DIAG[k]]  # noqa: E731
    q = rows[:, C_QUAT:C_QUAT + 4]
    yaw, pitch, roll = Rotation.from_quat(q, scalar_first=True).as_euler("ZYX").T
    trap = rows[0, C_PHASE] > 0.5
    series = {
        "airspeed_mps": tv("airspeed_mps")[:, None],
        "sink_rate_mps": tv("vd_mps")[:, None],
        "angle_of_attack_deg": DEG * tv("alpha_rad")[:, None],
        "attitude_deg": DEG * np.column_stack([roll, pitch, yaw]),
        "controls_deg": DEG * rows[:, C_CMD:C_CMD + 4],
        "throttle": rows[:, C_CMD + 4:C_CMD + 5],
        "deceleration_g": -tv("fx_mps2")[:, None] / GRAVITY_MPS2,
        "loop_us": rows[:, C_TIMING:C_TIMING + 2],
    }
    stroke = np.zeros((n, 3))
    theta = np.full(n, scene.hook_deployed_rad)
    if not trap:  # the observation stops at the threshold
        ob = lambda i: rows[:, C_OBS + i]  # noqa: E731
        series.update(cue_series(scene, scene.aim_x_m - ob(OBS_RANGE), ob(OBS_LATERAL), ob(OBS_HOOK_HEIGHT),
                                 ob(OBS_AIM_HEIGHT), ob(OBS_RANGE), -ob(OBS_RANGE_RATE), -ob(OBS_CLIMB_RATE),
                                 ob(OBS_ALPHA)))
    else:
        stroke = np.column_stack([dg(f"{g}_stroke_m") for g in GEAR_NAMES])
        theta = dg("hook_pitch_rad")
        kN = lambda *keys: np.column_stack([dg(k) for k in keys]) / 1e3  # noqa: E731
        series.update({
            "hook_load_kN": tv("hook_load_N")[:, None] / 1e3,
            "cable_tension_kN": kN("cable_left_N", "cable_right_N", "purchase_left_N", "purchase_right_N"),
            "gear_vertical_kN": kN(*(f"{g}_tire_N" for g in GEAR_NAMES)),
            "gear_lateral_kN": kN(*(f"{g}_tire_lat_N" for g in GEAR_NAMES)),
            "strut_stroke_m": stroke,
        })
    wire = np.where(tv("engaged") > 0.5, np.rint(tv("wire")), 0).astype(np.int64)
    return Tracks(t, rows[:, C_POS:C_POS + 3], q, theta, stroke, wire, series)


def _idle_priority() -> None:
    """Every thread of this process, and those they start: SCHED_IDLE where the platform has it
    (Linux: per thread), else nice 19."""
    if not hasattr(os, "SCHED_IDLE"):
        os.nice(19)
        return
    for tid in os.listdir("/proc/self/task"):
        try:
            os.sched_setscheduler(int(tid), os.SCHED_IDLE, os.sched_param(0))
        except ProcessLookupError:  # a thread that ended meanwhile
            pass


def _ring_columns(scene: Scene) -> int:
    return C_LINE + 2 * len(scene.purchase_rest_m) + 2


def _logger_main(ring_name: str, count_name: str, capacity: int, opts: ViewOptions, scene: Scene,
                 grpc_url: str | None, events, error_path: str) -> None:
    """The logger process: every FLUSH_S, the rows staged since the last batch into the recording.
    Once its recording is set up, it and its threads (rerun's batcher and sinks) run under
    SCHED_IDLE, so that they take a core only when the loop and the flight controller leave it idle.
    The setup runs at normal priority, a bounded piece of work, so that a busy machine cannot starve
    the start (at SCHED_IDLE beside two busy cores it had not started after 120 s). It ignores
    SIGINT and SIGTERM (a signal to the run's process group stops the loop, which then stops it in
    order), finishes when the loop asks or dies, and leaves what went wrong in error_path."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    parent = os.getppid()
    ring_shm, count_shm = shared_memory.SharedMemory(ring_name), shared_memory.SharedMemory(count_name)
    try:
        ring = np.ndarray((capacity, _ring_columns(scene)), dtype=np.float64, buffer=ring_shm.buf)
        count = np.ndarray((5,), dtype=np.int64, buffer=count_shm.buf)
        rec = Recording(opts, scene, grpc_url, name="hil")
        _idle_priority()
        count[K_READY] = 1
        done, dropped, sent_at = 0, 0, time.monotonic()
        while True:
            time.sleep(POLL_S)
            stopping = bool(count[K_STOP]) or os.getppid() != parent
            n = int(count[K_STAGED])
            if not stopping and n - done < capacity // 4 and time.monotonic() - sent_at < FLUSH_S:
                continue
            sent_at = time.monotonic()
            if n - done > capacity - 64:  # lapped: the oldest rows are being overwritten
                dropped += n - (capacity - 64) - done
                rec.event(float(ring[(n - 1) % capacity, C_T]), f"view: {dropped} frames dropped (logger behind)",
                          "WARN")
                done = n - (capacity - 64)
                count[K_DROPPED] = dropped
            if n > done:
                rows = ring[np.arange(done, n) % capacity]
                done = n
                cut = np.flatnonzero(np.diff(rows[:, C_PHASE]) != 0) + 1
                for part in np.split(rows, cut):
                    rec.send_tracks(rows_to_tracks(part, scene))
                    if part[0, C_PHASE] > 0.5:
                        rec.send_cable_lines(part[:, C_T], part[:, C_LINE:])
                count[K_SENT] = done
            while True:
                try:
                    t_s, text, level = events.get_nowait()
                except queue.Empty:
                    break
                rec.event(t_s, text, level)
            if stopping and int(count[K_STAGED]) == done:
                break
        rec.close()
    except Exception as exc:  # noqa: BLE001 -- whatever stopped the recording is the loop's to report
        Path(error_path).write_text(str(exc) if isinstance(exc, ViewError) else f"{type(exc).__name__}: {exc}")
        raise SystemExit(1) from None
    finally:
        del ring, count
        ring_shm.close()
        count_shm.close()


class LiveView:
    """The loop's side: `stage(plant)` once a frame (after the plant's step), `event(...)` for the
    loop's and the plant's events, `close()` at the end (waits for the logger to send the rest).
    ground_rom: the run's rom.runtime.GroundRom (its trap staging compiled before any clock starts),
    or None (a run without a trap)."""

    def __init__(self, opts: ViewOptions, scene: Scene, dt_s: float, grpc_url: str | None = None,
                 ground_rom=None):
        capacity = int(round(RING_S / dt_s))
        cols = _ring_columns(scene)
        self._ring_shm = shared_memory.SharedMemory(create=True, size=capacity * cols * 8)
        self._count_shm = shared_memory.SharedMemory(create=True, size=5 * 8)
        self.ring = np.ndarray((capacity, cols), dtype=np.float64, buffer=self._ring_shm.buf)
        self.count = np.ndarray((5,), dtype=np.int64, buffer=self._count_shm.buf)
        self.count[:] = 0
        self.lossless = False       # set by the loop in lockstep: wait for the logger rather than drop
        self._high = capacity // 2  # lossless: a lag beyond this waits until the logger is back to a quarter
        # Touch every page now: a fresh shared-memory page faults on its first write, which on the
        # loop's side cost about 3 us a frame (a page every few rows) for the ring's first pass.
        self.ring[:] = 0.0
        self.timing = np.zeros(2)   # the previous frame's compute and lateness [us], set by the loop
        self._warm_up(ground_rom)   # before the logger starts: it never sees the warm-up's rows
        ctx = mp.get_context("spawn")
        self._events = ctx.Queue()
        fd, self._error_path = tempfile.mkstemp(prefix="tailhook-view-", suffix=".err")
        os.close(fd)
        self._proc = ctx.Process(target=_logger_main, name="tailhook-view", daemon=True,
                                 args=(self._ring_shm.name, self._count_shm.name, capacity, opts, scene,
                                       grpc_url, self._events, self._error_path))
        self._proc.start()
        t_end = time.monotonic() + 120.0
        while not self.count[K_READY]:
            time.sleep(0.05)
            if not self._proc.is_alive() or time.monotonic() > t_end:
                self.close()  # raises the logger's error
                raise ViewError(f"the view's logger process did not start (exit code {self._proc.exitcode})")
        self._plant, self._phase, self._stage, self._handle = None, None, None, None

    def _warm_up(self, ground_rom) -> None:
        """Compile (or load) the staging kernels and their handles before any clock starts."""
        base = (self.ring, self.count, np.zeros(N_TRUTH), np.zeros(N_CMD), self.timing, np.zeros(N_OBS))
        stage_airborne(new_handle((*base, np.zeros(3), np.eye(3), np.zeros(3), 0.0, np.zeros((3, 3)), np.zeros((3, 3)),
                                   np.zeros((3, 3))), ()))
        if ground_rom is not None:
            gear_s = new_ground_state(ground_rom, 0.0, 0.0).gear
            stage_trap(new_handle((*base, np.zeros(13), np.zeros(len(DIAGNOSTICS)), ground_rom.arresting_gear, gear_s),
                                  ()))
        self.count[:] = 0

    def _bind(self, plant, cmd: np.ndarray) -> None:
        base = (self.ring, self.count, plant.truth, cmd, self.timing, plant.obs)
        if plant.phase == TRAP:
            su = plant.setup
            self._stage, model = stage_trap, (*base, su.x, su.ground.diag, su.rom.arresting_gear, su.ground.gear)
        else:
            st, c = plant.sim.state, plant.sim.model.carrier
            self._stage, model = stage_airborne, (*base, st.ship_pos, st.ship_dcm, c.ramp, c.angled, np.zeros((3, 3)),
                                                  np.zeros((3, 3)), np.zeros((3, 3)))
        self._handle = new_handle(model, ())
        self._plant, self._phase = plant, plant.phase

    def stage(self, plant, cmd: np.ndarray) -> None:
        """Stage the frame plant has just stepped with the commands cmd (the same array every frame)."""
        if plant is not self._plant or (plant.phase != self._phase and plant.phase == TRAP):
            self._bind(plant, cmd)
        if self._stage(self._handle) > self._high and self.lossless:
            self._wait_for_logger()

    def _wait_for_logger(self) -> None:
        """Lockstep: hold the loop until the logger is a quarter of the ring behind (or has died)."""
        while self.count[K_STAGED] - self.count[K_SENT] > self._high // 2 and self._proc.is_alive():
            time.sleep(0.002)

    def counters(self) -> dict:
        """Frames staged and frames the logger dropped (real time only)."""
        return {"frames_staged": int(self.count[K_STAGED]), "frames_dropped": int(self.count[K_DROPPED])}

    def event(self, t_s: float, text: str, level: str = "INFO") -> None:
        self._events.put_nowait((float(t_s), text, level))

    def close(self) -> None:
        """Stop the logger once it has sent everything; ViewError if the recording failed."""
        self.count[K_STOP] = 1
        self._proc.join(timeout=120.0)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join()
        self._events.cancel_join_thread()  # a dead logger leaves the queue's pipe unread: never wait on it
        self._events.close()
        error = Path(self._error_path).read_text()
        os.unlink(self._error_path)
        del self.ring, self.count
        for shm in (self._ring_shm, self._count_shm):
            shm.close()
            shm.unlink()
        if error or self._proc.exitcode != 0:
            raise ViewError(error or f"the live view's logger exited with {self._proc.exitcode}")
