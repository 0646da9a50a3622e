"""Build a simulation (model, state, control law) from configuration, starting from a trimmed state."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.optimize

from ..airframe.dynamics import airframe_derivative
from ..airframe.model import AirframeModel, build_airframe
from ..airframe.rigid_body import N_STATE, QUAT, VEL
from ..config import Config
from ..control.interface import CMD_ELEVATOR, CMD_FLAP, CMD_THROTTLE, N_CMD, OBS_AIRSPEED
from ..control.reference_law import LawParams, LawState, build_law, new_law_state
from ..environment.air_wake import build_air_wake
from ..environment.carrier import beam_angle, build_carrier
from ..environment.deck_motion import build_deck_motion, stationary_start
from ..environment.rng import seed_streams
from ..frames import euler_to_quat_py, quat_to_dcm
from .simulation import N_STREAMS, SimModel, SimState, new_state, observe, update_environment


class Sim(NamedTuple):
    model: SimModel
    state: SimState
    law: LawParams
    law_state: LawState


TRIM_STARTS = ([0.0, 0.1, 0.3], [-0.05, 0.2, 0.5], [0.05, 0.0, 0.2], [-0.1, 0.3, 0.8])  # elevator, flap [rad], throttle


def solve_level_trim(af: AirframeModel, airspeed: float, alpha: float, gamma: float = 0.0) -> np.ndarray:
    """Commands (N_CMD) for steady, wings-level flight in still air at airspeed, alpha and flight-path
    angle gamma (rad, negative descending): elevator, flap and throttle such that the body
    accelerations u', w', q' vanish."""
    x = np.zeros(N_STATE)
    x[VEL], x[VEL + 2] = airspeed * math.cos(alpha), airspeed * math.sin(alpha)
    x[QUAT:QUAT + 4] = euler_to_quat_py(0.0, alpha + gamma, 0.0)
    out, dcm, coef, wrench = np.zeros(N_STATE), np.zeros((3, 3)), np.zeros(6), np.zeros(6)

    def residual(u):
        surfaces = np.array([u[0], 0.0, 0.0, u[1]])
        params = (af, surfaces, u[2] * af.thrust_mil, np.zeros(3), np.zeros(6), dcm, coef, wrench)
        airframe_derivative(0.0, x, params, out)
        return [out[VEL] / 9.81, out[VEL + 2] / 9.81, out[10 + 1]]

    # The aero tables are piecewise linear: from a start near a kink fsolve can stall, so try a few.
    # The residual decides: at a kink fsolve can report no progress from a root it already holds.
    for start in TRIM_STARTS:
        sol, info, ok, msg = scipy.optimize.fsolve(residual, start, full_output=True, xtol=1e-12)
        if max(abs(np.array(residual(sol)))) <= 1e-8:
            break
    else:
        raise RuntimeError(f"no trim at {airspeed:.1f} m/s, alpha {math.degrees(alpha):.2f} deg, "
                           f"gamma {math.degrees(gamma):.2f} deg: {msg}")
    cmd = np.zeros(N_CMD)
    cmd[CMD_ELEVATOR], cmd[CMD_FLAP], cmd[CMD_THROTTLE] = sol
    lo, hi = af.surface_lo, af.surface_hi
    if not (lo[0] <= sol[0] <= hi[0] and lo[3] <= sol[1] <= hi[3] and af.throttle_lo <= sol[2] <= af.throttle_hi):
        raise RuntimeError(f"trim at {airspeed:.1f} m/s needs commands outside their limits: {sol}")
    return cmd


def _stride(case: dict, key: str) -> int:
    """Physics steps per interval `key` of a scenario case (at least one)."""
    return max(1, round(case[key] / case["dt_s"]))


def _start_environment(model: SimModel, st: SimState, seed: int) -> None:
    """Seed the random streams and put every random process in its stationary distribution."""
    st.rng[:] = seed_streams(seed, N_STREAMS)
    init = np.random.default_rng(seed)
    if model.deck.enabled:
        st.deck_x[:] = stationary_start(model.deck, init.standard_normal((6, 2)))
    st.wake_x[:6] = init.standard_normal(6)
    st.wake_x[6] = init.uniform(0.0, 2.0 * math.pi)
    observe(model, st)
    update_environment(model, st)
    observe(model, st)


def _place(st: SimState, af: AirframeModel, hook_n: np.ndarray, airspeed: float, alpha: float,
           roll: float, pitch: float, heading: float, wind_n: np.ndarray) -> None:
    """Aircraft with its hook point at hook_n, flying at airspeed along its heading."""
    q = euler_to_quat_py(roll, pitch, heading)
    dcm = np.zeros((3, 3))
    quat_to_dcm(q, 0, dcm)
    st.x[:3] = hook_n - dcm @ af.hook_point
    st.x[QUAT:QUAT + 4] = q
    gamma = pitch - alpha
    v_air_n = airspeed * np.array([math.cos(gamma) * math.cos(heading), math.cos(gamma) * math.sin(heading),
                                   -math.sin(gamma)])
    st.x[VEL:VEL + 3] = dcm.T @ (v_air_n + wind_n)


class Gate(NamedTuple):
    """Where an approach starts instead of the level segment: on the glide path `range_m` [m] from
    the aim point (horizontal, along the landing axis), the hook `glide_slope_error_m` above the beam
    and `lineup_error_m` to starboard of the centreline, at `airspeed_mps` (air-relative), wings
    level, descending along the air-mass glide path with the descent's trim."""
    range_m: float
    glide_slope_error_m: float
    lineup_error_m: float
    airspeed_mps: float


GATE_LEVEL_MARGIN_M = 10.0  # the law's level segment lies this far above the beam at the gate


def build_approach(cfg: Config, gate: Gate | None = None) -> Sim:
    """The default scenario: level flight, then the glide path to the engagement threshold; or, with
    a gate, the glide path from the gate."""
    sc = cfg.scenario["approach"]
    af = build_airframe(cfg)
    carrier = build_carrier(cfg.carrier, cfg.environment)
    v, alpha = sc["airspeed_mps"], math.radians(sc["alpha_deg"])
    beam = beam_angle(v, math.radians(sc["glide_slope_deg"]), carrier.wod_along_axis)
    env_stride = _stride(sc, "environment_interval_s")
    level_height = sc["start_height_m"]
    if gate is not None:
        level_height = max(level_height, gate.range_m * math.tan(beam) + GATE_LEVEL_MARGIN_M)
    model = SimModel(
        airframe=af, carrier=carrier, deck=build_deck_motion(cfg.environment, env_stride * sc["dt_s"]),
        wake=build_air_wake(cfg.environment), dt=sc["dt_s"], with_carrier=True,
        threshold=sc["engagement_threshold_m"], beam_tan=math.tan(beam),
        level_height=level_height, log_stride=_stride(sc, "log_interval_s"), env_stride=env_stride,
    )
    trim = solve_level_trim(af, v, alpha)
    descent = solve_level_trim(af, v, alpha, -math.radians(sc["glide_slope_deg"]))
    st = new_state()
    # Start on the extended landing axis, level, `level_flight_s` of closure before the glide path
    # (or at the gate, on it).
    psi = carrier.heading + carrier.angled
    axis = np.array([math.cos(psi), math.sin(psi), 0.0])
    ca, sa = math.cos(carrier.angled), math.sin(carrier.angled)
    aim_ship = carrier.ramp + carrier.aim_from_ramp * np.array([ca, sa, 0.0])
    ch, sh = math.cos(carrier.heading), math.sin(carrier.heading)
    heading_dcm = np.array([[ch, -sh, 0.0], [sh, ch, 0.0], [0.0, 0.0, 1.0]])
    aim_n = carrier.start + heading_dcm @ aim_ship
    across = np.array([-axis[1], axis[0], 0.0])
    if gate is None:
        closure = v - carrier.wod_along_axis
        range0 = sc["start_height_m"] / math.tan(beam) + sc["level_flight_s"] * closure
        hook0 = aim_n - range0 * axis + np.array([0.0, 0.0, -sc["start_height_m"]])
        v0, pitch0, start = v, alpha, trim
    else:
        height = gate.range_m * math.tan(beam) + gate.glide_slope_error_m
        hook0 = aim_n - gate.range_m * axis + gate.lineup_error_m * across + np.array([0.0, 0.0, -height])
        v0, pitch0, start = gate.airspeed_mps, alpha - math.radians(sc["glide_slope_deg"]), descent
    # Crab so that the ground track follows the landing axis, which moves sideways with the ship.
    v_ship = carrier.speed * np.array([ch, sh, 0.0])
    crab = math.asin(float((v_ship - carrier.ambient_wind) @ across) / v0)
    _place(st, af, hook0, v0, alpha, 0.0, pitch0, psi + crab, carrier.ambient_wind)
    st.surfaces[:] = start[:4]
    st.thrust[0] = start[CMD_THROTTLE] * af.thrust_mil
    st.cmd[:] = start
    st.obs[OBS_AIRSPEED] = v0
    _start_environment(model, st, cfg.environment["seed"])
    law = build_law(cfg, trim, alpha, v, level_height=level_height, beam_tan=math.tan(beam),
                    glide_path=True, lineup=True, lock=descent)
    return Sim(model, st, law, new_law_state())


def build_trim_case(cfg: Config) -> Sim:
    """The paper's trim case over open sea: from an off-trim attitude to steady level flight."""
    sc = cfg.scenario["trim"]
    af = build_airframe(cfg)
    # Open sea: the carrier's geometry is unused; no wind, no wake, no deck motion.
    calm = cfg.with_value("environment", "air_wake.enabled", False).with_value(
        "environment", "deck_motion.enabled", False).with_value("environment", "wind_over_deck.speed_mps", 0.0)
    carrier = build_carrier(calm.carrier, calm.environment)._replace(speed=0.0, ambient_wind=np.zeros(3))
    v, alpha = sc["airspeed_mps"], math.radians(sc["alpha_deg"])
    trim = solve_level_trim(af, v, alpha)
    env_stride = _stride(sc, "environment_interval_s")
    model = SimModel(
        airframe=af, carrier=carrier, deck=build_deck_motion(calm.environment, env_stride * sc["dt_s"]),
        wake=build_air_wake(calm.environment), dt=sc["dt_s"], with_carrier=False, threshold=-1.0,
        beam_tan=0.0, level_height=0.0, log_stride=_stride(sc, "log_interval_s"), env_stride=env_stride,
    )
    st = new_state()
    roll, pitch = math.radians(sc["roll_deg"]), math.radians(sc["pitch_deg"])
    # "Longitudinal speed 67 m/s": level flight path, the attitude given; alpha is the pitch.
    hook_alt = sc["altitude_m"]
    _place(st, af, np.array([0.0, 0.0, -hook_alt]), v, pitch, roll, pitch, 0.0, np.zeros(3))
    st.surfaces[:] = trim[:4]
    st.thrust[0] = trim[CMD_THROTTLE] * af.thrust_mil
    st.cmd[:] = trim
    st.obs[OBS_AIRSPEED] = v
    _start_environment(model, st, cfg.environment["seed"])
    law = build_law(cfg, trim, alpha, v, level_height=hook_alt, beam_tan=0.0, glide_path=False,
                    lineup=False, lock=None)
    return Sim(model, st, law, new_law_state())
