"""The trap with the full-order backend: handover from the approach (paper 3.1 steps 1-2), the flight
model's aerodynamic and thrust loads on the full-order airframe (steps 3-4), the partitioned form
(the airframe integrated here by RK4, the ground components by the full-order model through the
ground-loads seam), and the `--scenario arrest` start at the threshold with given engaging conditions.

Frame of the full-order model: the landing-area frame at the handover (x along the landing axis from
the ramp, y to starboard, z down), moving with the ship's velocity at that instant. Deck motion is
frozen during the trap (periods of 8-15 s against a 3 s trap); so is the air: ambient wind plus the
wake at the handover.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from fullorder.arrest import ArrestResult, ArrestRun, ArrestSetup, BodyState

from ..airframe.dynamics import airframe_rk4_step, airframe_wrench
from ..airframe.model import AirframeModel, build_airframe
from ..airframe.propulsion import spool
from ..airframe.rigid_body import N_STATE, QUAT, RATE, VEL
from ..config import Config, ConfigError
from ..environment.carrier import build_carrier, wind_vectors
from ..frames import euler_to_quat_py, quat_to_dcm
from .build import solve_level_trim


def arrest_setup(cfg: Config) -> ArrestSetup:
    return ArrestSetup(cfg.arresting_gear, cfg.landing_gear, cfg.hook, cfg.aircraft,
                       tuple(cfg.carrier["wires"]["distance_from_ramp_m"]), cfg.scenario["arrest"])


@dataclass
class Handover:
    """The airframe at the switch to the full-order model, in its frame."""
    pose: BodyState
    wind: np.ndarray          # (3,) air velocity in the frame [m/s]
    surfaces: np.ndarray      # (4,) rad, locked
    thrust_N: float
    t_s: float                # scenario time at the handover


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def handover_from_approach(cfg: Config, sim) -> Handover:
    """The approach's state at the engagement threshold, moved into the landing-area frame."""
    st, carrier = sim.state, sim.model.carrier
    r_ln = st.ship_dcm @ _rz(carrier.angled)  # landing-area frame -> NED
    origin = st.ship_pos + st.ship_dcm @ carrier.ramp
    dcm = np.zeros((3, 3))
    quat_to_dcm(st.x, QUAT, dcm)
    v_n = dcm @ st.x[VEL:VEL + 3]
    pose = BodyState(r_ln.T @ (st.x[:3] - origin), r_ln.T @ (v_n - st.ship_vel), r_ln.T @ dcm,
                     r_ln.T @ dcm @ st.x[RATE:RATE + 3])
    return Handover(pose, r_ln.T @ (st.wind_n - st.ship_vel), st.surfaces.copy(), float(st.thrust[0]), float(st.t[0]))


def handover_at_threshold(cfg: Config) -> Handover:
    """`--scenario arrest`: the aircraft at the threshold with scenario [arrest]'s engaging conditions
    (speed relative to the deck, sink rate, attitude, hook height and place), controls at descent trim."""
    a, ap = cfg.scenario["arrest"], cfg.scenario["approach"]
    af = build_airframe(cfg)
    r = np.zeros((3, 3))
    quat_to_dcm(euler_to_quat_py(math.radians(a["roll_deg"]), math.radians(a["pitch_deg"]),
                                 math.radians(a["yaw_deg"])), 0, r)
    hook = np.array([a["x_from_ramp_m"], a["lateral_offset_m"], -a["hook_height_m"]])
    pose = BodyState(hook - r @ af.hook_point, np.array([a["engaging_speed_mps"], 0.0, a["sink_rate_mps"]]), r,
                     np.zeros(3))
    carrier = build_carrier(cfg.carrier, cfg.environment)
    ambient, _ = wind_vectors(cfg.carrier, cfg.environment["wind_over_deck"])
    v_ship = carrier.speed * np.array([math.cos(carrier.heading), math.sin(carrier.heading), 0.0])
    r_ln = _rz(carrier.heading + carrier.angled)
    cmd = solve_level_trim(af, ap["airspeed_mps"], math.radians(ap["alpha_deg"]), -math.radians(ap["glide_slope_deg"]))
    surfaces = np.array([cmd[0], cmd[1], cmd[2], cmd[3]])
    return Handover(pose, r_ln.T @ (ambient - v_ship), surfaces, float(cmd[4] * af.thrust_mil), 0.0)


class FlightModelLoads:
    """The flight model on the full-order airframe: aerodynamic and thrust wrench with the surfaces
    locked and the engine spooling to the arrest throttle; and, for the partitioned form, the RK4
    airframe with the ground wrench as its external wrench."""

    def __init__(self, af: AirframeModel, handover: Handover, throttle: float):
        self.af, self.wind, self.surfaces = af, handover.wind, handover.surfaces
        self.thrust, self.throttle = handover.thrust_N, throttle
        self.t_last = 0.0
        self.x = np.zeros(N_STATE)
        self.set_state(handover.pose)
        self.dcm, self.coef, self.wrench = np.zeros((3, 3)), np.zeros(6), np.zeros(6)
        self.ext = np.zeros(6)
        self.work = tuple(np.zeros(N_STATE) for _ in range(5))

    def set_state(self, body: BodyState) -> None:
        r = body.attitude
        q = Rotation.from_matrix(r).as_quat()  # x, y, z, w
        self.x[:3] = body.position
        self.x[VEL:VEL + 3] = r.T @ body.velocity
        self.x[QUAT:QUAT + 4] = (q[3], q[0], q[1], q[2])
        self.x[RATE:RATE + 3] = r.T @ body.angular_velocity

    def body_state(self) -> BodyState:
        quat_to_dcm(self.x, QUAT, self.dcm)
        r = self.dcm.copy()
        return BodyState(self.x[:3].copy(), r @ self.x[VEL:VEL + 3], r, r @ self.x[RATE:RATE + 3])

    def _spool(self, t: float) -> None:
        self.thrust = spool(self.thrust, self.throttle, self.af.thrust_mil, self.af.spool_tau, t - self.t_last)
        self.t_last = t

    def __call__(self, t: float, body: BodyState):
        """Monolithic form: aerodynamic + thrust force and moment on the airframe (model frame)."""
        self._spool(t)
        self.set_state(body)
        airframe_wrench(self.af, self.x, self.surfaces, self.thrust, self.wind, self.dcm, self.coef, self.wrench)
        r = body.attitude
        return r @ self.wrench[:3], r @ self.wrench[3:]

    def step(self, t: float, dt: float, ground_wrench: np.ndarray) -> BodyState:
        """Partitioned form: one RK4 step of the airframe with the ground wrench (model frame)."""
        self._spool(t)
        quat_to_dcm(self.x, QUAT, self.dcm)
        self.ext[:3] = self.dcm.T @ ground_wrench[:3]
        self.ext[3:] = self.dcm.T @ ground_wrench[3:]
        params = (self.af, self.surfaces, self.thrust, self.wind, self.ext, self.dcm, self.coef, self.wrench)
        airframe_rk4_step(t, self.x, dt, params, self.work)
        return self.body_state()


def run_trap(cfg: Config, handover: Handover, partitioned: bool = False, progress=None,
             snapshot_interval_s: float | None = None) -> ArrestResult:
    """The full-order trap from the handover until the aircraft stops (or the time limit);
    snapshot_interval_s: keep full-state snapshots at this interval (ArrestResult.snapshots)."""
    af = build_airframe(cfg)
    flight = FlightModelLoads(af, handover, cfg.scenario["arrest"]["throttle"])
    setup = arrest_setup(cfg)
    length = cfg.carrier["deck"]["landing_area_length_m"]
    try:
        common = dict(progress=progress, landing_length_m=length, snapshot_interval_s=snapshot_interval_s)
        run = (ArrestRun(setup, handover.pose, airframe=flight.step, **common) if partitioned else
               ArrestRun(setup, handover.pose, loads=flight, **common))
    except ValueError as exc:  # geometry or parameters the builders reject
        raise ConfigError(f"full-order model: {exc}") from None
    if partitioned:
        # The full-order model carries the gears and hook: the flight model's airframe the rest.
        mass, inertia = run.attached_share_body()
        rest = af.inertia - inertia
        flight.af = af._replace(mass=af.mass - mass, inertia=rest, inertia_inv=np.linalg.inv(rest))
    return run.run()
