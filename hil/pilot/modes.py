"""The pilot's stick through the flight-control modes into the commands (compiled, once a frame).

Stick: STICK_PITCH (+ back: nose up), STICK_ROLL (+ right), STICK_YAW (+ right), each in [-1, 1];
STICK_THROTTLE in [0, 1].
- direct: the stick commands body rates, the reference law's inner rate loop moves the surfaces
  (pitch, roll and yaw rate limits of control.toml at full deflection, the sideslip loop's coordination
  on top of the yaw); the throttle lever sets the throttle; the flap stays at its trim.
- dlc (flight-path mode, after the Magic Carpet system the paper cites): the pitch stick commands the
  rate of the flight path's angle below the deck (gamma_rate at full deflection); a path reference
  starts where the hook is and moves along that angle with the deck. The hook's height error against
  it sets the pitch attitude (on-speed AoA plus the path's angle plus the path loop's correction, held
  by the law's pitch loop through the inner rate loop) and, for the fast response, the DLC flap (the
  law's path gains without their integral: the flap returns to its trim once the attitude has taken
  the correction over); the autothrottle holds the angle of attack on-speed. The roll stick commands a
  bank angle (the law's roll limit at full deflection). With the stick released the path is held:
  established on the glide path, the aircraft stays on it.
- wave-off (from either mode, for the rest of the pass): full throttle, wings level, the path
  reference climbing at the wave-off angle.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..control.interface import (CMD_FLAP, CMD_THROTTLE, OBS_AIM_HEIGHT, OBS_AIM_HEIGHT_RATE, OBS_ALPHA, OBS_PITCH,
                                 OBS_RANGE, OBS_RANGE_RATE, OBS_ROLL)
from ..control.pid import N_PID_STATE, P_INT, filtered_rate, pid
from ..control.reference_law import G_ALPHA, G_PATH, G_ROLL, _loop, coordinated_yaw_rate, inner_loop

STICK_PITCH, STICK_ROLL, STICK_YAW, STICK_THROTTLE = range(4)
N_STICK = 4
DIRECT, DLC = 0, 1
MODES = ("direct", "dlc")
# PilotState.path: the DLC path reference
P_H_REF, P_GAMMA, P_ACTIVE, P_WAVEOFF = range(4)
# PilotParams.gains rows (kp, ki, kd), PilotState.pids rows: the dlc mode's own loops
F_PATH_PITCH, F_ALPHA_THROTTLE = range(2)


class PilotParams(NamedTuple):
    mode: int                  # DIRECT or DLC
    gamma_rate: float          # rad/s of the path angle at full pitch stick (dlc)
    waveoff_climb: float       # rad, the path's climb angle in a wave-off
    throttle_hi: float         # the throttle's upper limit (a wave-off's throttle)
    gains: np.ndarray          # (2, 3) dlc: the hook's height error [m, m/s] -> pitch attitude [rad];
                               # the AoA error [rad, rad/s] -> throttle
    path_pitch_limit: float    # rad, the most the path loop adds to the pitch attitude


class PilotState(NamedTuple):
    path: np.ndarray           # (4,): h_ref [m above the aim point], gamma [rad below the deck], active, wave-off
    pids: np.ndarray           # (2, N_PID_STATE): the F_* loops


def new_pilot_state() -> PilotState:
    return PilotState(np.zeros(4), np.zeros((2, N_PID_STATE)))


@njit(cache=True)
def pilot_step(law, law_st, pp, pst, obs, stick, dt, cmd):
    """The commands for the next dt into cmd from the stick (N_STICK) and the observation obs."""
    path = pst.path
    waveoff = path[P_WAVEOFF] != 0.0
    if pp.mode == DIRECT and not waveoff:
        ql, pl, rl = law.rate_limits[0], law.rate_limits[1], law.rate_limits[2]
        r_cmd = min(rl, max(-rl, coordinated_yaw_rate(law, law_st, obs, dt) + stick[STICK_YAW] * rl))
        inner_loop(law, law_st, obs, stick[STICK_PITCH] * ql, stick[STICK_ROLL] * pl, r_cmd, dt, cmd)
        cmd[CMD_FLAP] = law.trim[CMD_FLAP]
        cmd[CMD_THROTTLE] = min(law.hi[CMD_THROTTLE], max(law.lo[CMD_THROTTLE],
                                                          stick[STICK_THROTTLE] * law.hi[CMD_THROTTLE]))
        return
    closure = -obs[OBS_RANGE_RATE]
    if path[P_ACTIVE] == 0.0:  # start the reference on the hook's present path
        path[P_ACTIVE] = 1.0
        path[P_H_REF] = obs[OBS_AIM_HEIGHT]
        path[P_GAMMA] = math.atan2(-obs[OBS_AIM_HEIGHT_RATE], max(closure, 1.0))
        if pp.gains[F_PATH_PITCH, 1] > 0.0:  # bumpless: the path loop's integral starts at the present attitude
            offset = obs[OBS_PITCH] - (law.alpha_cmd - path[P_GAMMA])
            pst.pids[F_PATH_PITCH, P_INT] = min(pp.path_pitch_limit, max(-pp.path_pitch_limit, offset)) / pp.gains[F_PATH_PITCH, 1]
    if waveoff:
        path[P_GAMMA] = -pp.waveoff_climb
        roll_cmd = 0.0
    else:
        path[P_GAMMA] -= stick[STICK_PITCH] * pp.gamma_rate * dt
        roll_cmd = stick[STICK_ROLL] * law.roll_limit
    h_rate = -closure * math.tan(path[P_GAMMA])
    path[P_H_REF] += h_rate * dt
    e_h = min(law.path_error_limit, max(-law.path_error_limit, path[P_H_REF] - obs[OBS_AIM_HEIGHT]))
    e_h_rate = h_rate - obs[OBS_AIM_HEIGHT_RATE]
    trim, lo, hi = law.trim, law.lo, law.hi
    g = law.gains
    cmd[CMD_FLAP] = min(hi[CMD_FLAP], max(lo[CMD_FLAP], trim[CMD_FLAP] + g[G_PATH, 0] * e_h + g[G_PATH, 2] * e_h_rate))
    lim = pp.path_pitch_limit
    pitch_cmd = law.alpha_cmd - path[P_GAMMA] + pid(pp.gains, pst.pids, F_PATH_PITCH, e_h, e_h_rate, dt, -lim, lim)
    ql, pl = law.rate_limits[0], law.rate_limits[1]
    q_cmd = _loop(law, law_st, G_ALPHA, pitch_cmd - obs[OBS_PITCH], dt, -ql, ql)
    p_cmd = _loop(law, law_st, G_ROLL, roll_cmd - obs[OBS_ROLL], dt, -pl, pl)
    inner_loop(law, law_st, obs, q_cmd, p_cmd, coordinated_yaw_rate(law, law_st, obs, dt), dt, cmd)
    if waveoff:
        cmd[CMD_THROTTLE] = pp.throttle_hi
    else:
        e_a = obs[OBS_ALPHA] - law.alpha_cmd
        cmd[CMD_THROTTLE] = trim[CMD_THROTTLE] + pid(pp.gains, pst.pids, F_ALPHA_THROTTLE, e_a,
                                                     filtered_rate(pst.pids, F_ALPHA_THROTTLE, e_a, dt, law.tf), dt,
                                                     lo[CMD_THROTTLE] - trim[CMD_THROTTLE],
                                                     hi[CMD_THROTTLE] - trim[CMD_THROTTLE])


def glide_path_error_m(obs: np.ndarray, beam_tan: float) -> float:
    """The hook's height above the glide path [m] (the meatball high: +)."""
    return float(obs[OBS_AIM_HEIGHT] - obs[OBS_RANGE] * beam_tan)
