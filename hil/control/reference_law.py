"""The reference control law of the paper (section 2.2.4, Table 1) with direct lift control.

Outer loop: angle-of-attack, roll and sideslip errors -> body-rate commands. Inner loop: body-rate
errors -> equivalent elevator, aileron, equivalent rudder. Guidance: the hook's height error against
the glide path (or a level height) -> DLC flap; lateral offset from the landing axis -> roll command;
airspeed error -> throttle (autothrottle). Commands are increments on the trim commands. Once the hook
is below the lock height, the DLC flap locks and line-up stops (see law_step).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..airframe.rigid_body import GRAVITY_MPS2
from ..config import Config
from .interface import (
    CMD_AILERON, CMD_ELEVATOR, CMD_FLAP, CMD_RUDDER, CMD_THROTTLE, OBS_AIM_HEIGHT,
    OBS_AIM_HEIGHT_RATE, OBS_AIRSPEED, OBS_ALPHA, OBS_BETA, OBS_HOOK_HEIGHT, OBS_LATERAL,
    OBS_LATERAL_RATE, OBS_P, OBS_PITCH, OBS_Q, OBS_R, OBS_RANGE, OBS_RANGE_RATE, OBS_ROLL,
)
from .pid import N_PID_STATE, filtered_rate, pid

G_ALPHA, G_ROLL, G_SIDESLIP, G_QRATE, G_PRATE, G_RRATE, G_PATH, G_LINEUP, G_SPEED = range(9)
N_LOOPS = 9


class LawParams(NamedTuple):
    gains: np.ndarray        # (9, 3) kp, ki, kd per loop (G_* rows)
    rate_limits: np.ndarray  # (3,) rad/s: pitch, roll, yaw rate commands
    tf: float                # s, derivative filter
    lo: np.ndarray           # (5,) command lower limits (surfaces rad, throttle)
    hi: np.ndarray           # (5,)
    trim: np.ndarray         # (5,) trim commands (feed-forward)
    roll_limit: float        # rad
    path_error_limit: float  # m
    lock_height: float       # m; negative: never lock
    lock_flap: float         # rad, flap held once locked: the trim of the steady descent
    lock_throttle: float     # throttle held once locked: the trim of the steady descent
    alpha_cmd: float         # rad
    airspeed_cmd: float      # m/s
    beam_tan: float          # tan of the deck-frame glide-path angle
    level_height: float      # m, hook height above the aim point held in level flight
    glide_path: bool         # track the glide path once it is below the level height
    lineup: bool             # lateral guidance on the landing axis


class LawState(NamedTuple):
    pids: np.ndarray   # (9, N_PID_STATE)
    locked: np.ndarray  # (1,) 1.0 once locked near the deck


def build_law(cfg: Config, trim: np.ndarray, alpha_cmd_rad: float, airspeed_cmd: float,
              level_height: float, beam_tan: float, glide_path: bool, lineup: bool,
              lock: np.ndarray | None) -> LawParams:
    """lock: commands (N_CMD) of the steady descent whose flap and throttle are held below the lock
    height; None: no lock."""
    c = cfg.control
    loops = [c["outer_loop"]["alpha"], c["outer_loop"]["roll"], c["outer_loop"]["sideslip"],
             c["inner_loop"]["pitch_rate"], c["inner_loop"]["roll_rate"], c["inner_loop"]["yaw_rate"],
             c["guidance"]["path_gains"], c["guidance"]["lineup_gains"], c["guidance"]["airspeed_gains"]]
    s = c["surfaces"]
    lim = c["rate_command_limits"]
    return LawParams(
        gains=np.array([[g["kp"], g["ki"], g["kd"]] for g in loops]),
        rate_limits=np.radians([lim["pitch_rate_dps"], lim["roll_rate_dps"], lim["yaw_rate_dps"]]),
        tf=c["derivative_filter"]["time_constant_s"],
        lo=np.array([*np.radians([s["elevator_deg"][0], s["aileron_deg"][0], s["rudder_deg"][0],
                                  s["flap_deg"][0]]), s["throttle"][0]]),
        hi=np.array([*np.radians([s["elevator_deg"][1], s["aileron_deg"][1], s["rudder_deg"][1],
                                  s["flap_deg"][1]]), s["throttle"][1]]),
        trim=np.asarray(trim, dtype=np.float64).copy(),
        roll_limit=math.radians(c["guidance"]["roll_command_limit_deg"]),
        path_error_limit=c["guidance"]["path_error_limit_m"],
        lock_height=c["guidance"]["surface_lock_hook_height_m"] if lock is not None else -1.0,
        lock_flap=0.0 if lock is None else float(lock[CMD_FLAP]),
        lock_throttle=0.0 if lock is None else float(lock[CMD_THROTTLE]),
        alpha_cmd=alpha_cmd_rad, airspeed_cmd=airspeed_cmd, beam_tan=beam_tan,
        level_height=level_height, glide_path=glide_path, lineup=lineup,
    )


def new_law_state() -> LawState:
    return LawState(np.zeros((N_LOOPS, N_PID_STATE)), np.zeros(1))


@njit(cache=True, inline="always")
def _loop(law, st, k, error, dt, lo, hi):
    """A Table 1 loop: PID with the derivative of the error, filtered."""
    rate = filtered_rate(st.pids, k, error, dt, law.tf)
    return pid(law.gains, st.pids, k, error, rate, dt, lo, hi)


@njit(cache=True, inline="always")
def law_step(law, st, obs, dt, cmd):
    """Write the commands for the next dt into cmd (N_CMD) from the observation obs."""
    # Guidance: path reference for the hook (glide path below the level height) -> DLC flap.
    h_gs = obs[OBS_RANGE] * law.beam_tan
    if law.glide_path and h_gs < law.level_height:
        h_ref, h_ref_rate = h_gs, obs[OBS_RANGE_RATE] * law.beam_tan
    else:
        h_ref, h_ref_rate = law.level_height, 0.0
    flap = path_flap(law, st, h_ref - obs[OBS_AIM_HEIGHT], h_ref_rate - obs[OBS_AIM_HEIGHT_RATE], dt)
    # Line-up: offset to starboard -> roll to port.
    roll_cmd = 0.0
    if law.lineup:
        roll_cmd = pid(law.gains, st.pids, G_LINEUP, -obs[OBS_LATERAL], -obs[OBS_LATERAL_RATE],
                       dt, -law.roll_limit, law.roll_limit)
    # Lock near the deck (paper 2.2.4): the DLC flap and the throttle go to the trim of the steady
    # descent and stay there, and line-up stops (wings level); the attitude loops keep the angle of
    # attack and the sideslip. With angle of attack, flap and thrust fixed, the aircraft returns to the
    # trimmed glide whatever the last correction was (holding airspeed instead would leave the flight
    # path neutrally stable).
    if st.locked[0] == 0.0 and obs[OBS_HOOK_HEIGHT] < law.lock_height:
        st.locked[0] = 1.0
    if st.locked[0] != 0.0:
        flap, roll_cmd = law.lock_flap, 0.0
    # Outer loop: attitude errors -> rate commands.
    ql, pl = law.rate_limits[0], law.rate_limits[1]
    q_cmd = _loop(law, st, G_ALPHA, law.alpha_cmd - obs[OBS_ALPHA], dt, -ql, ql)
    p_cmd = _loop(law, st, G_ROLL, roll_cmd - obs[OBS_ROLL], dt, -pl, pl)
    inner_loop(law, st, obs, q_cmd, p_cmd, coordinated_yaw_rate(law, st, obs, dt), dt, cmd)
    # Autothrottle (off once locked).
    cmd[CMD_THROTTLE] = law.lock_throttle if st.locked[0] != 0.0 else autothrottle(law, st, obs, dt)
    cmd[CMD_FLAP] = flap


@njit(cache=True, inline="always")
def coordinated_yaw_rate(law, st, obs, dt):
    """The yaw-rate command: the sideslip loop plus the coordinated turn's rate [rad/s]."""
    rl = law.rate_limits[2]
    speed = max(obs[OBS_AIRSPEED], 1.0)
    turn = GRAVITY_MPS2 * math.sin(obs[OBS_ROLL]) * math.cos(obs[OBS_PITCH]) / speed
    r_cmd = -_loop(law, st, G_SIDESLIP, -obs[OBS_BETA], dt, -rl, rl) + turn
    return min(rl, max(-rl, r_cmd))


@njit(cache=True, inline="always")
def inner_loop(law, st, obs, q_cmd, p_cmd, r_cmd, dt, cmd):
    """Rate errors -> elevator, aileron, rudder into cmd (positive elevator is trailing edge down:
    nose down)."""
    trim, lo, hi = law.trim, law.lo, law.hi
    cmd[CMD_ELEVATOR] = trim[CMD_ELEVATOR] - _loop(law, st, G_QRATE, q_cmd - obs[OBS_Q], dt,
                                                   trim[CMD_ELEVATOR] - hi[CMD_ELEVATOR],
                                                   trim[CMD_ELEVATOR] - lo[CMD_ELEVATOR])
    cmd[CMD_AILERON] = trim[CMD_AILERON] + _loop(law, st, G_PRATE, p_cmd - obs[OBS_P], dt,
                                                 lo[CMD_AILERON] - trim[CMD_AILERON], hi[CMD_AILERON] - trim[CMD_AILERON])
    cmd[CMD_RUDDER] = trim[CMD_RUDDER] + _loop(law, st, G_RRATE, r_cmd - obs[OBS_R], dt,
                                               lo[CMD_RUDDER] - trim[CMD_RUDDER], hi[CMD_RUDDER] - trim[CMD_RUDDER])


@njit(cache=True, inline="always")
def autothrottle(law, st, obs, dt):
    """Airspeed error -> throttle."""
    trim, lo, hi = law.trim, law.lo, law.hi
    return trim[CMD_THROTTLE] + _loop(law, st, G_SPEED, law.airspeed_cmd - obs[OBS_AIRSPEED], dt,
                                      lo[CMD_THROTTLE] - trim[CMD_THROTTLE], hi[CMD_THROTTLE] - trim[CMD_THROTTLE])


@njit(cache=True, inline="always")
def path_flap(law, st, e_path, e_path_rate, dt):
    """The DLC flap from the hook's height error against its path reference [m, m/s]."""
    trim, lo, hi = law.trim, law.lo, law.hi
    e = min(law.path_error_limit, max(-law.path_error_limit, e_path))
    return trim[CMD_FLAP] + pid(law.gains, st.pids, G_PATH, e, e_path_rate, dt, lo[CMD_FLAP] - trim[CMD_FLAP],
                                hi[CMD_FLAP] - trim[CMD_FLAP])


class ReferenceLaw:
    """The reference law as a FlightController (for step-by-step drivers and external processes)."""

    def __init__(self, params: LawParams):
        self.params = params
        self.state = new_law_state()

    def reset(self, obs: np.ndarray) -> None:
        self.state = new_law_state()

    def update(self, obs: np.ndarray, dt: float, cmd_out: np.ndarray) -> None:
        law_step(self.params, self.state, obs, dt, cmd_out)


