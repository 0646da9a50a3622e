"""The simulation: a frozen model (airframe, carrier, deck motion, air wake) and a preallocated
mutable state, stepped by compiled functions that allocate nothing.

One physics step (`plant_step`): actuators and engine advance toward the commands, RK4 integrates
the airframe over dt with wind, surfaces and thrust held, then the environment (deck motion, ship
kinematics, air wake at the aircraft) advances to the new time and the observation is refreshed.
The controller runs between steps: `law_step` for the built-in law inside `run_batch`, or any
FlightController from Python with `plant_step` alone.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..airframe.dynamics import airframe_rk4_step, airframe_wrench
from ..airframe.aero import air_angles
from ..airframe.model import AirframeModel
from ..airframe.propulsion import actuate, spool
from ..airframe.rigid_body import N_STATE, QUAT, RATE, VEL
from ..control.interface import (
    N_CMD, N_OBS, OBS_AIM_HEIGHT, OBS_AIM_HEIGHT_RATE, OBS_AIRSPEED, OBS_ALPHA, OBS_ALTITUDE,
    OBS_BETA, OBS_CLIMB_RATE, OBS_HOOK_HEIGHT, OBS_LATERAL, OBS_LATERAL_RATE, OBS_P, OBS_PITCH,
    OBS_Q, OBS_R, OBS_RANGE, OBS_RANGE_RATE, OBS_ROLL, OBS_TIME, OBS_YAW, CMD_THROTTLE,
)
from ..control.reference_law import law_step
from ..environment.air_wake import N_WAKE_STATE, N_WAKE_STREAMS, AirWakeModel, air_wake_step
from ..environment.carrier import CarrierModel, landing_frame_point, ship_kinematics
from ..environment.deck_motion import DeckMotionModel, deck_motion_step
from ..frames import quat_to_dcm, quat_to_euler
from .phases import PHASE_BOLTER, PHASE_DESCENT, PHASE_LEVEL, PHASE_THRESHOLD, update_phase

N_STREAMS = 6 + N_WAKE_STREAMS  # deck motion axes, then wake components
FAR_RANGE_M = 1.0e9  # range reported when there is no carrier (open-sea trim)

LOG_CHANNELS = (
    "t_s", "north_m", "east_m", "down_m", "u_mps", "v_mps", "w_mps", "roll_rad", "pitch_rad",
    "yaw_rad", "p_rps", "q_rps", "r_rps", "airspeed_mps", "alpha_rad", "beta_rad", "elevator_rad",
    "aileron_rad", "rudder_rad", "flap_rad", "throttle", "thrust_N", "hook_height_m", "aim_height_m",
    "range_m", "lateral_m", "climb_rate_mps", "range_rate_mps", "force_x_N", "force_y_N",
    "force_z_N", "moment_x_Nm", "moment_y_Nm", "moment_z_Nm", "wake_u_mps", "wake_v_mps",
    "wake_w_mps", "ship_heave_m", "ship_pitch_rad", "ship_roll_rad", "gamma_air_rad", "phase",
)
LOG = {name: i for i, name in enumerate(LOG_CHANNELS)}
N_LOG = len(LOG_CHANNELS)


class SimModel(NamedTuple):
    airframe: AirframeModel
    carrier: CarrierModel
    deck: DeckMotionModel
    wake: AirWakeModel
    dt: float
    with_carrier: bool      # False: open sea (trim case); heights are above sea level
    threshold: float        # m, hook height above the deck that ends the airborne phase
    beam_tan: float         # glide-path slope, for the phase logic
    level_height: float     # m, hook height above the aim point in level flight
    log_stride: int         # physics steps per log row
    env_stride: int         # physics steps per update of the deck motion and the air wake


class SimState(NamedTuple):
    t: np.ndarray           # (1,) s
    x: np.ndarray           # (13,) airframe state
    surfaces: np.ndarray    # (4,) rad
    thrust: np.ndarray      # (1,) N
    cmd: np.ndarray         # (N_CMD,) latest commands
    obs: np.ndarray         # (N_OBS,) observation at t
    wind_n: np.ndarray      # (3,) air velocity NED m/s at the aircraft
    wake: np.ndarray        # (3,) wake components u, v, w (landing-axis frame)
    deck_x: np.ndarray      # (6, 2) deck-motion filter states
    motion: np.ndarray      # (12,) deck-motion displacements and rates at t
    motion_held: np.ndarray  # (12,) the same at the last environment update, t_env
    t_env: np.ndarray       # (1,) s
    steps: np.ndarray       # (1,) int64 physics steps taken
    hook_deck: np.ndarray   # (3,) hook point: x from the ramp along the landing axis, y, height [m]
    wake_x: np.ndarray      # (N_WAKE_STATE,)
    rng: np.ndarray         # (N_STREAMS,) uint64
    ship_pos: np.ndarray    # (3,) NED
    ship_vel: np.ndarray    # (3,)
    ship_omega: np.ndarray  # (3,)
    ship_dcm: np.ndarray    # (3, 3) ship -> NED
    ship_quat: np.ndarray   # (4,) scratch
    ext: np.ndarray         # (6,) external force [N] and moment [N m], body: the ground-loads seam
    rk_work: tuple          # (k1, k2, k3, k4, xt), each (13,)
    dcm: np.ndarray         # (3, 3) scratch
    coef: np.ndarray        # (6,) scratch: aerodynamic coefficients
    wrench: np.ndarray      # (6,) scratch: aerodynamic + thrust wrench
    vec: np.ndarray         # (12,) scratch
    phase: np.ndarray       # (1,) PHASE_*
    events: np.ndarray      # (4,) t_capture, ramp clearance, hook x from the ramp at the end, unused


def new_state() -> SimState:
    return SimState(
        t=np.zeros(1), x=np.zeros(N_STATE), surfaces=np.zeros(4), thrust=np.zeros(1),
        cmd=np.zeros(N_CMD), obs=np.zeros(N_OBS), wind_n=np.zeros(3), wake=np.zeros(3),
        deck_x=np.zeros((6, 2)), motion=np.zeros(12), motion_held=np.zeros(12), t_env=np.zeros(1),
        steps=np.zeros(1, dtype=np.int64), hook_deck=np.zeros(3), wake_x=np.zeros(N_WAKE_STATE),
        rng=np.zeros(N_STREAMS, dtype=np.uint64), ship_pos=np.zeros(3), ship_vel=np.zeros(3),
        ship_omega=np.zeros(3), ship_dcm=np.eye(3), ship_quat=np.zeros(4), ext=np.zeros(6),
        rk_work=tuple(np.zeros(N_STATE) for _ in range(5)), dcm=np.zeros((3, 3)),
        coef=np.zeros(6), wrench=np.zeros(6), vec=np.zeros(12), phase=np.zeros(1),
        events=np.full(4, np.nan),
    )


@njit(cache=True, inline="always")
def _landing_axis(model):
    """(north, east) of the level landing axis on the ship's mean heading: the glide path and the
    line-up reference are stabilised against the ship's rotations, like an optical landing system."""
    psi = model.carrier.heading + model.carrier.angled
    return math.cos(psi), math.sin(psi)


@njit(cache=True, inline="always")
def update_environment(model, st):
    """Ship kinematics at st.t and the air (ambient wind + wake) at the aircraft.

    Every env_stride steps the deck-motion filters and the wake processes advance by env_stride dt;
    in between, the deck motion is extrapolated with its rates and the wake is held.
    """
    ex, ey = _landing_axis(model)
    if st.steps[0] % model.env_stride == 0:
        dt_env = model.env_stride * model.dt
        deck_motion_step(model.deck, st.deck_x, st.rng, 0, st.motion_held)
        st.t_env[0] = st.t[0]
        x_m = (st.x[0] - st.ship_pos[0]) * ex + (st.x[1] - st.ship_pos[1]) * ey
        if not model.with_carrier:
            x_m = -FAR_RANGE_M
        air_wake_step(model.wake, st.wake_x, st.rng, 6, x_m, st.obs[OBS_AIRSPEED], st.t[0], dt_env, st.wake)
    since = st.t[0] - st.t_env[0]
    for i in range(6):
        st.motion[i] = st.motion_held[i] + st.motion_held[6 + i] * since
        st.motion[6 + i] = st.motion_held[6 + i]
    ship_kinematics(model.carrier, st.motion, st.t[0], st.ship_pos, st.ship_vel, st.ship_omega,
                    st.ship_dcm, st.ship_quat)
    u, v, w = st.wake[0], st.wake[1], st.wake[2]
    amb = model.carrier.ambient_wind
    st.wind_n[0] = amb[0] - u * ex - v * ey
    st.wind_n[1] = amb[1] - u * ey + v * ex
    st.wind_n[2] = amb[2] - w


@njit(cache=True, inline="always")
def observe(model, st):
    """Refresh st.obs from the airframe and ship state at st.t."""
    x, obs, dcm, vec = st.x, st.obs, st.dcm, st.vec
    quat_to_dcm(x, QUAT, dcm)
    for i in range(3):  # air-relative velocity, body frame
        vec[i] = x[VEL + i] - (dcm[0, i] * st.wind_n[0] + dcm[1, i] * st.wind_n[1] + dcm[2, i] * st.wind_n[2])
    speed, alpha, beta = air_angles(vec[0], vec[1], vec[2])
    phi, theta, psi = quat_to_euler(x, QUAT)
    obs[OBS_TIME], obs[OBS_AIRSPEED], obs[OBS_ALPHA], obs[OBS_BETA] = st.t[0], speed, alpha, beta
    obs[OBS_ROLL], obs[OBS_PITCH], obs[OBS_YAW] = phi, theta, psi
    obs[OBS_P], obs[OBS_Q], obs[OBS_R] = x[RATE], x[RATE + 1], x[RATE + 2]
    # Hook point and its velocity (NED): p + R r, R (v + omega x r).
    r = model.airframe.hook_point
    p, q, rr = x[RATE], x[RATE + 1], x[RATE + 2]
    vb0 = x[VEL] + q * r[2] - rr * r[1]
    vb1 = x[VEL + 1] + rr * r[0] - p * r[2]
    vb2 = x[VEL + 2] + p * r[1] - q * r[0]
    for i in range(3):
        vec[3 + i] = x[i] + dcm[i, 0] * r[0] + dcm[i, 1] * r[1] + dcm[i, 2] * r[2]
        vec[6 + i] = dcm[i, 0] * vb0 + dcm[i, 1] * vb1 + dcm[i, 2] * vb2
    climb = -(dcm[2, 0] * x[VEL] + dcm[2, 1] * x[VEL + 1] + dcm[2, 2] * x[VEL + 2])
    obs[OBS_CLIMB_RATE], obs[OBS_ALTITUDE] = climb, -x[2]
    if not model.with_carrier:
        obs[OBS_HOOK_HEIGHT] = obs[OBS_AIM_HEIGHT] = -vec[5]
        obs[OBS_AIM_HEIGHT_RATE] = -vec[8]
        obs[OBS_RANGE], obs[OBS_RANGE_RATE] = FAR_RANGE_M, 0.0
        obs[OBS_LATERAL] = obs[OBS_LATERAL_RATE] = 0.0
        return
    c = model.carrier
    xl, yl, height = landing_frame_point(c, st.ship_pos, st.ship_dcm, vec[3], vec[4], vec[5])
    if xl < 0.0:
        # Aft of the ramp there is no deck below the hook: its height is taken above the ramp point,
        # vertically, so that the deck's pitch does not swing an extended deck plane far aft.
        sd = st.ship_dcm
        ramp_down = st.ship_pos[2] + sd[2, 0] * c.ramp[0] + sd[2, 1] * c.ramp[1] + sd[2, 2] * c.ramp[2]
        height = ramp_down - vec[5]
    st.hook_deck[0], st.hook_deck[1], st.hook_deck[2] = xl, yl, height
    obs[OBS_HOOK_HEIGHT] = height
    # Aim point on the deck, its velocity, and the hook relative to it in the level landing frame.
    ca, sa = math.cos(c.angled), math.sin(c.angled)
    ax = c.ramp[0] + c.aim_from_ramp * ca
    ay = c.ramp[1] + c.aim_from_ramp * sa
    az = c.ramp[2]
    sd, w = st.ship_dcm, st.ship_omega
    for i in range(3):
        vec[9 + i] = sd[i, 0] * ax + sd[i, 1] * ay + sd[i, 2] * az  # aim point rel. ship CoM, NED
    d0 = vec[3] - st.ship_pos[0] - vec[9]
    d1 = vec[4] - st.ship_pos[1] - vec[10]
    d2 = vec[5] - st.ship_pos[2] - vec[11]
    dv0 = vec[6] - st.ship_vel[0] - (w[1] * vec[11] - w[2] * vec[10])
    dv1 = vec[7] - st.ship_vel[1] - (w[2] * vec[9] - w[0] * vec[11])
    dv2 = vec[8] - st.ship_vel[2] - (w[0] * vec[10] - w[1] * vec[9])
    ex, ey = _landing_axis(model)
    obs[OBS_RANGE] = -(d0 * ex + d1 * ey)
    obs[OBS_RANGE_RATE] = -(dv0 * ex + dv1 * ey)
    obs[OBS_LATERAL] = -d0 * ey + d1 * ex
    obs[OBS_LATERAL_RATE] = -dv0 * ey + dv1 * ex
    obs[OBS_AIM_HEIGHT] = -d2
    obs[OBS_AIM_HEIGHT_RATE] = -dv2


@njit(cache=True, inline="always")
def plant_step(model, st):
    """Advance the plant by one physics step with the commands in st.cmd."""
    dt, af = model.dt, model.airframe
    for i in range(4):
        st.surfaces[i] = actuate(st.surfaces[i], st.cmd[i], af.surface_lo[i], af.surface_hi[i],
                                 af.surface_rate[i], af.surface_tau[i], dt)
    throttle = min(af.throttle_hi, max(af.throttle_lo, st.cmd[CMD_THROTTLE]))
    st.thrust[0] = spool(st.thrust[0], throttle, af.thrust_mil, af.spool_tau, dt)
    params = (af, st.surfaces, st.thrust[0], st.wind_n, st.ext, st.dcm, st.coef, st.wrench)
    airframe_rk4_step(st.t[0], st.x, dt, params, st.rk_work)
    st.t[0] += dt
    st.steps[0] += 1
    update_environment(model, st)
    observe(model, st)


@njit(cache=True)
def log_row(model, st, out):
    """Write one time-history row (LOG_CHANNELS) into out."""
    x, obs = st.x, st.obs
    out[0] = st.t[0]
    for i in range(6):
        out[1 + i] = x[i]
    out[7], out[8], out[9] = obs[OBS_ROLL], obs[OBS_PITCH], obs[OBS_YAW]
    out[10], out[11], out[12] = x[RATE], x[RATE + 1], x[RATE + 2]
    out[13], out[14], out[15] = obs[OBS_AIRSPEED], obs[OBS_ALPHA], obs[OBS_BETA]
    for i in range(4):
        out[16 + i] = st.surfaces[i]
    out[20], out[21] = st.cmd[CMD_THROTTLE], st.thrust[0]
    out[22], out[23], out[24] = obs[OBS_HOOK_HEIGHT], obs[OBS_AIM_HEIGHT], obs[OBS_RANGE]
    out[25], out[26], out[27] = obs[OBS_LATERAL], obs[OBS_CLIMB_RATE], obs[OBS_RANGE_RATE]
    airframe_wrench(model.airframe, x, st.surfaces, st.thrust[0], st.wind_n, st.dcm, st.coef, st.wrench)
    for i in range(6):
        out[28 + i] = st.wrench[i]
    for i in range(3):
        out[34 + i] = st.wake[i]
    out[37], out[38], out[39] = st.motion[2], st.motion[4], st.motion[3]
    dcm, wn = st.dcm, st.wind_n
    down_air = 0.0  # vertical air-relative velocity, NED
    for i in range(3):
        down_air += dcm[2, i] * x[VEL + i]
    down_air -= wn[2]
    out[40] = math.asin(min(1.0, max(-1.0, -down_air / max(obs[OBS_AIRSPEED], 1e-9))))
    out[41] = st.phase[0]


@njit(cache=True, inline="always")
def _finite(x):
    for v in x:
        if not math.isfinite(v):
            return False
    return True


@njit(cache=True, inline="always")
def airborne_frame(model, st):
    """One physics step with the commands in st.cmd, then the phase and its events (glide-path
    capture, ramp clearance, the hook's place at the end). Returns False if the state blew up."""
    prev_x = st.hook_deck[0]
    plant_step(model, st)
    if not _finite(st.x):
        return False
    phase = update_phase(st.phase[0], st.obs, st.hook_deck[0], model.beam_tan, model.level_height,
                         model.threshold, model.carrier.landing_length, model.with_carrier)
    if phase == PHASE_DESCENT and st.phase[0] == PHASE_LEVEL:
        st.events[0] = st.t[0]
    st.phase[0] = phase
    if model.with_carrier:
        x_hook = st.hook_deck[0]
        if prev_x < 0.0 <= x_hook:
            st.events[1] = st.obs[OBS_HOOK_HEIGHT]
        if phase == PHASE_THRESHOLD or phase == PHASE_BOLTER:
            st.events[2] = x_hook
    return True


@njit(cache=True)
def run_batch(model, st, law, law_st, n_steps, log):
    """Fly with the built-in law for up to n_steps, until the engagement threshold or a bolter.

    Returns (steps taken, log rows written, finite): finite is False if the state blew up.
    """
    rows = 0
    for k in range(n_steps):
        if k % model.log_stride == 0 and rows < log.shape[0]:
            log_row(model, st, log[rows])
            rows += 1
        law_step(law, law_st, st.obs, model.dt, st.cmd)
        if not airborne_frame(model, st):
            return k + 1, rows, False
        if st.phase[0] == PHASE_THRESHOLD or st.phase[0] == PHASE_BOLTER:
            if rows < log.shape[0]:
                log_row(model, st, log[rows])
                rows += 1
            return k + 1, rows, True
    return n_steps, rows, True
