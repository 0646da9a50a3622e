"""The arrested landing with the full-order model (paper 2.2-2.3, 3.1): airframe, three landing gears,
hook and the arresting gear of one wire at a time, in the landing-area frame (x along the landing
axis from the ramp, y to starboard, z down; it moves with the ship's velocity at the handover and
the deck plane is z = 0: deck motion is frozen over the few seconds of the trap).

Two forms of the same model:
- monolithic (the paper's): the airframe is a rigid body inside the Newmark system; aerodynamic and
  thrust loads come from the caller's `loads(t, body) -> (force, moment)` (model frame), evaluated
  once per step at its start (the paper's step 4);
- partitioned: the airframe is integrated by the caller, `airframe(t, dt, wrench) -> BodyState`, with
  the ground wrench of the last step (the ground-loads seam); the full-order model takes the airframe's
  motion as prescribed and returns the reaction on it.

Only the wire ahead of the hook is in the model: when the throat passes a wire without catching it,
the model is rebuilt with the next one (same airframe, gear and hook nodes, whose state carries
over; the new wire starts at rest), which keeps the banded matrix narrow.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from .components.arresting_gear import ArrestingGearParts, add_arresting_gear
from .components.hook import HookParts, add_hook, add_throat_contact
from .components.landing_gear import LandingGearParts, add_landing_gear
from .elements.beam import max_stress_Pa
from .elements.rotation import rot_log
from .integrators.generalized_alpha import generalized_alpha, hht, newmark
from .interface import InterfaceProbe
from .model import (E_DISSIPATED, E_EXTERNAL, E_KINETIC, E_STRAIN, FEModel, FEState, ModelBuilder, beam_subset,
                    new_state, transfer_state)
from .solver import Solver

GRAVITY_MPS2 = 9.80665
PASSED_WIRE_M = 1.0   # the throat this far past a wire without catching it: the wire is missed
GEAR_NAMES = ("nose", "main_left", "main_right")
PARTS = (*GEAR_NAMES, "hook", "wire")   # what a model can hold; the wire needs the hook

CHANNELS = (
    "t_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "roll_rad", "pitch_rad", "yaw_rad",
    "p_rps", "q_rps", "r_rps", "hook_load_N", "hook_fx_N", "hook_fy_N", "hook_fz_N", "cable_left_N",
    "cable_right_N", "purchase_left_N", "purchase_right_N", "payout_m", "hook_stress_Pa",
    "hook_pitch_rad", "hook_yaw_rad", "throat_x_m", "throat_z_m", "point_height_m",
    *(f"{g}_{q}" for g in GEAR_NAMES for q in ("tire_N", "tire_long_N", "tire_lat_N", "stroke_m", "strut_N",
                                                  "gas_N", "oil_N")),
    "energy_kinetic_J", "energy_stored_J", "energy_dissipated_J", "energy_external_J", "wire", "engaged",
    "quat_w", "quat_x", "quat_y", "quat_z", "throat_y_m", "throat_vx_mps", "throat_vy_mps", "throat_vz_mps",
    *(f"{c}_on_airframe_{q}" for c in (*GEAR_NAMES, "hook")
      for q in ("fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm")),
)
COL = {c: i for i, c in enumerate(CHANNELS)}


@dataclass
class BodyState:
    """The airframe's rigid-body state in the model frame: CG position [m], velocity [m/s], attitude
    (body -> frame), angular velocity [rad/s, frame]."""
    position: np.ndarray
    velocity: np.ndarray
    attitude: np.ndarray
    angular_velocity: np.ndarray


@dataclass(frozen=True)
class ArrestSetup:
    """Everything the model is built from: the TOML sections and the run settings."""
    arresting_gear: dict
    landing_gear: dict
    hook: dict
    aircraft: dict            # aircraft.toml: mass, gear, hook geometry
    wires_x_m: tuple          # wire positions along the landing axis from the ramp
    arrest: dict              # scenario.toml [arrest]


@dataclass
class ArrestResult:
    summary: dict
    log: np.ndarray           # (rows, len(CHANNELS))
    setup: ArrestSetup = field(repr=False)
    snapshots: list = field(default_factory=list, repr=False)  # SnapshotSegment, if asked for
    lines: np.ndarray | None = field(default=None, repr=False)  # the ROM backend: the cables' state per log row
                                                                # (rom.runtime.arresting_gear_line)
    hook_stress_inputs: np.ndarray | None = field(default=None, repr=False)  # the ROM backend: the lumped hook's
                                                # stress inputs per log row (rom.lumped.hook_stress.hook_end_forces)


ELEMENT_OUTPUTS = ("bar_force", "spring_force", "contact_force", "segment_force", "sheave_force", "strut_out",
                   "tire_out", "torsion_out", "beam_force", "beam_stress")  # FEState's per-element forces


class SnapshotSegment:
    """Full-state snapshots (u, v, a; each node's rotation as a rotation vector) and the elements'
    forces (ELEMENT_OUTPUTS, as FEState holds them) while one model was in use: what POD and ECSW
    are trained on. The model's reference positions, dof map and lumped masses come with them."""

    def __init__(self, model: FEModel, wire_index: int, node_ranges: dict):
        self.model, self.wire_index, self.node_ranges = model, wire_index, node_ranges
        self._rows: dict[str, list] = {k: [] for k in ("t_s", "u", "v", "a", "rotvec", *ELEMENT_OUTPUTS)}
        self.arrays: dict[str, np.ndarray] = {}

    def add(self, st: FEState) -> None:
        rows = self._rows
        rows["t_s"].append(float(st.t[0]))
        for k in ("u", "v", "a"):
            rows[k].append(getattr(st, k).copy())
        rows["rotvec"].append(Rotation.from_matrix(st.rot).as_rotvec())
        for k in ELEMENT_OUTPUTS:
            rows[k].append(getattr(st, k).copy())

    def finish(self) -> "SnapshotSegment":
        self.arrays = {k: np.asarray(v, dtype=float) for k, v in self._rows.items()}
        self.arrays.update(x0=self.model.x0, dof=self.model.dof, mass=self.model.mass)
        return self


def _scheme(arrest: dict):
    kind = arrest["scheme"]
    return newmark() if kind == "newmark" else hht(arrest["hht_alpha"]) if kind == "hht" else generalized_alpha(arrest["rho_inf"])


def _inertia(aircraft: dict) -> np.ndarray:
    m = aircraft["mass"]
    return np.array([[m["ixx_kg_m2"], 0.0, -m["ixz_kg_m2"]], [0.0, m["iyy_kg_m2"], 0.0],
                     [-m["ixz_kg_m2"], 0.0, m["izz_kg_m2"]]])


@dataclass
class _Built:
    model: FEModel
    body: int
    gears: dict                 # GEAR_NAMES -> LandingGearParts, the gears built
    hook: HookParts | None
    wire: ArrestingGearParts | None
    wire_index: int           # 0-based, -1 none
    group: int                # the throat's capture group, -1 none
    n_aircraft_nodes: int
    hook_beams: np.ndarray
    attached_mass_kg: float       # gears and hook
    attached_inertia: np.ndarray  # (3, 3) kg m^2 about the CG, model frame at the build pose
    node_ranges: dict             # part ("airframe", GEAR_NAMES, "hook", "wire") -> (first, stop) node
    probes: dict                  # GEAR_NAMES, "hook" -> InterfaceProbe of its load on the airframe


def _check_parts(parts) -> tuple:
    parts = tuple(parts)
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        raise ValueError(f"unknown model parts {unknown}; allowed: {', '.join(PARTS)}")
    if "wire" in parts and "hook" not in parts:
        raise ValueError("a model with the wire needs the hook (its throat catches the pendant)")
    return parts


def build_model(setup: ArrestSetup, pose: BodyState, wire_index: int, y_fine_m: float, prescribed_body: bool,
                parts=PARTS) -> _Built:
    """The full-order model at the airframe's pose (all rotations start at the identity, so body-frame
    data are rotated into the frame here), with the given parts (PARTS) and wire `wire_index` (-1:
    none; ignored without "wire" in parts)."""
    parts = _check_parts(parts)
    b = ModelBuilder(gravity=(0.0, 0.0, GRAVITY_MPS2))
    r0, x_cg = pose.attitude, pose.position
    body = b.add_node(x_cg, 6)
    ranges = {"airframe": (0, 1)}
    ac = setup.aircraft
    if prescribed_body:  # the caller moves the airframe: a massless body carrying the attachments
        b.add_rigid_body(body, 0.0, np.eye(3) * 1e-6)
        for c in range(6):
            b.prescribe(body, c, [0.0, 1.0], [0.0, 0.0])
    else:
        b.add_rigid_body(body, ac["mass"]["mass_kg"], r0 @ _inertia(ac) @ r0.T)
    lg = setup.landing_gear
    gears = {}
    for name in GEAR_NAMES:
        if name in parts:
            first = len(b.nodes)
            gears[name] = add_landing_gear(b, body, lg["nose" if name == "nose" else "main"], lg["strut"],
                                           ac["gear"][f"{name}_m"], x_cg, r0)
            ranges[name] = (first, len(b.nodes))
    hook = None
    if "hook" in parts:
        first = len(b.nodes)
        hook = add_hook(b, body, setup.hook, ac["hook"], x_cg, r0)
        ranges["hook"] = (first, len(b.nodes))
    n_aircraft = len(b.nodes)
    attached = _attached_share(b, body, {int(t[1]) for t in b.tires}, n_aircraft)
    if not prescribed_body:  # Table 2 is the whole aircraft: the body carries what the parts do not
        b.node_mass[body][:3] -= attached[0]
        k = next(i for i, r in enumerate(b.rigid) if r[0] == body)
        b.rigid[k] = (body, b.rigid[k][1] - attached[1])
        if b.node_mass[body][0] <= 0.0 or np.linalg.eigvalsh(b.rigid[k][1]).min() <= 0.0:
            raise ValueError("the gears and hook weigh more than the aircraft, or carry more of its inertia")
    wire, group = None, -1
    if wire_index >= 0 and "wire" in parts:
        wire = add_arresting_gear(b, setup.arresting_gear, setup.wires_x_m[wire_index], y_fine_m)
        ranges["wire"] = (n_aircraft, len(b.nodes))
        group = add_throat_contact(b, setup.hook, setup.arresting_gear, hook.throat, wire)
    else:
        wire_index = -1
    model = b.build()
    probes = {name: InterfaceProbe(model, body, struts=[g.strut]) for name, g in gears.items()}
    if hook is not None:
        probes["hook"] = InterfaceProbe(model, body, joints=list(hook.lug_joints), torsion_springs=list(hook.hold_down))
    hook_beams = np.array(hook.beams if hook is not None else [], dtype=np.int64)
    return _Built(model, body, gears, hook, wire, wire_index, group, n_aircraft, hook_beams, *attached, ranges, probes)



@dataclass(frozen=True)
class WireModel:
    """One wire's arresting gear with the hook's throat as a massless node whose three dofs are
    prescribed (model.pres_dofs, x y z): the arresting gear as a component driven by the throat's path.
    Its pendant does not slide through the throat (the POD-ECSW wire reduces this model, and its
    sampled mesh cannot carry the slide, which needs each side's whole rope)."""
    model: FEModel
    throat: int
    group: int
    wire: ArrestingGearParts
    throat_start_m: np.ndarray   # (3,) the throat node's reference position


def build_wire_model(setup: ArrestSetup, wire_index: int, y_fine_m: float, throat_start_m) -> WireModel:
    """The arresting gear of wire `wire_index` (fine pendant elements around y_fine_m) and a throat
    node at throat_start_m [m, landing-area frame], its displacement given at each step."""
    b = ModelBuilder(gravity=(0.0, 0.0, GRAVITY_MPS2))
    start = np.asarray(throat_start_m, float)
    throat = b.add_node(start, 3)
    for c in range(3):
        b.prescribe(throat, c, [0.0, 1.0], [0.0, 0.0])
    wire = add_arresting_gear(b, setup.arresting_gear, setup.wires_x_m[wire_index], y_fine_m)
    group = add_throat_contact(b, setup.hook, setup.arresting_gear, throat, wire, slide=False)
    return WireModel(b.build(), throat, group, wire, start)

def _attached_share(b: ModelBuilder, body: int, spin_nodes: set, n_aircraft: int) -> tuple[float, np.ndarray]:
    """Mass [kg] and inertia about the CG [kg m^2, model frame] of the gears and the hook: Table 2's
    mass and inertia are the whole aircraft's, so the airframe body (or the flight model's airframe,
    in the partitioned form) carries the rest."""
    x_cg = b.nodes[body]
    mass, inertia = 0.0, np.zeros((3, 3))
    for k in range(n_aircraft):
        if k == body or k in spin_nodes:
            continue
        m = b.node_mass[k][0]
        r = b.nodes[k] - x_cg
        mass += m
        inertia += m * (np.dot(r, r) * np.eye(3) - np.outer(r, r)) + np.diag(b.node_mass[k][3:])
    return mass, inertia


def _rigid_velocity(model: FEModel, st: FEState, pose: BodyState, n_nodes: int, skip: set) -> None:
    """Velocities of the first n_nodes nodes moving rigidly with the airframe (spin nodes in skip)."""
    for k in range(n_nodes):
        if k in skip:
            continue
        d = model.dof[k]
        r = model.x0[k] - pose.position
        st.v[d[:3]] = pose.velocity + np.cross(pose.angular_velocity, r)
        if d[3] >= 0:
            st.v[d[3:]] = pose.angular_velocity


def _wire_ahead(setup: ArrestSetup, x_throat: float, start: int = 0) -> int:
    for k in range(start, setup.arresting_gear["wires"]["count"]):
        if setup.wires_x_m[k] > x_throat - PASSED_WIRE_M:
            return k
    return -1


class ArrestRun:
    """One trap with the full-order model: `run()` steps from the handover pose until the aircraft
    stops, misses every wire and leaves the landing area, or reaches the time limit."""

    def __init__(self, setup: ArrestSetup, pose: BodyState, loads: Callable | None = None,
                 airframe: Callable | None = None, progress: Callable | None = None, landing_length_m: float = 220.0,
                 parts=PARTS, throat_force: Callable | None = None, snapshot_interval_s: float | None = None,
                 on_log: Callable | None = None):
        """parts: what the model holds (PARTS); throat_force(t) -> (3,) N: a load on the hook's throat
        (component runs of the hook alone); snapshot_interval_s: keep full-state and element-force
        snapshots at this interval (ArrestResult.snapshots); on_log(run): called with this run after
        each row of its log (a probe of the model's state, tools/pendant_probe.py)."""
        if (loads is None) == (airframe is None):
            raise ValueError("give loads (monolithic) or airframe (partitioned), not both")
        self.parts = _check_parts(parts)
        if throat_force is not None and "hook" not in self.parts:
            raise ValueError("a throat force needs the hook in the model")
        self.setup, self.loads, self.airframe, self.progress = setup, loads, airframe, progress
        self.throat_force = throat_force
        self.snapshot_interval_s = snapshot_interval_s
        self.on_log = on_log
        self.partitioned = airframe is not None
        self.landing_length_m = landing_length_m
        self.dt = setup.arrest["dt_s"]
        self.pose = pose
        self.t0 = 0.0
        throat0 = self._throat_guess(pose)
        self.built = self._build(_wire_ahead(setup, throat0[0]), pose)
        self.st = new_state(self.built.model)
        _rigid_velocity(self.built.model, self.st, pose, self.built.n_aircraft_nodes, self._spin_nodes())
        self.solver = Solver(self.built.model, self.dt, _scheme(setup.arrest))
        self.solver.start(self.st)
        self.hook_stress_peak = np.zeros(len(self.built.hook_beams))  # Pa, per hook beam over the run
        self.snapshots: list[SnapshotSegment] = []
        self.wrench_row = np.zeros(6)

    def attached_share_body(self) -> tuple[float, np.ndarray]:
        """Mass [kg] and inertia about the CG [kg m^2, body frame] of the gears and hook: what the
        flight model's airframe leaves out in the partitioned form."""
        r0 = self.pose.attitude
        return self.built.attached_mass_kg, r0.T @ self.built.attached_inertia @ r0

    def _throat_guess(self, pose: BodyState) -> np.ndarray:
        h = self.setup.aircraft["hook"]
        ang = math.radians(h["deployed_angle_deg"])
        r = np.asarray(h["pivot_m"]) + h["length_m"] * np.array([-math.cos(ang), 0.0, math.sin(ang)])
        return pose.position + pose.attitude @ r

    def _spin_nodes(self) -> set:
        return {int(n) for n in self.built.model.tires.nodes[:, 1]}

    def _build(self, wire_index: int, pose: BodyState) -> _Built:
        y = 0.0
        if wire_index >= 0:  # fine pendant elements where the throat will cross the wire
            xt = self._throat_guess(pose)
            dx = self.setup.wires_x_m[wire_index] - xt[0]
            y = xt[1] + pose.velocity[1] * dx / max(pose.velocity[0], 1.0)
        return build_model(self.setup, pose, wire_index, y, self.partitioned, self.parts)

    def body_state(self) -> BodyState:
        m, st, b = self.built.model, self.st, self.built.body
        d = m.dof[b]
        return BodyState(m.x0[b] + st.u[d[:3]], st.v[d[:3]].copy(), st.rot[b] @ self.pose.attitude, st.v[d[3:]].copy())

    def _switch_wire(self, next_wire: int) -> None:
        """Rebuild with the next wire (or none); the airframe, gear and hook carry on."""
        old, st = self.built, self.st
        pose = self.body_state()
        # The aircraft's nodes keep their places: build at the original pose, with the new wire.
        built = build_model(self.setup, self.pose, next_wire, self._fine_y(next_wire, pose), self.partitioned,
                            self.parts)
        self.built = built
        self.st = transfer_state(st, built.model, old.n_aircraft_nodes)
        self.solver = Solver(built.model, self.dt, _scheme(self.setup.arrest))

    def _fine_y(self, wire_index: int, pose: BodyState) -> float:
        if wire_index < 0:
            return 0.0
        xt = self._node_position(self.built.hook.throat)
        dx = self.setup.wires_x_m[wire_index] - xt[0]
        return float(xt[1] + pose.velocity[1] * dx / max(pose.velocity[0], 1.0))

    def _node_position(self, node: int) -> np.ndarray:
        m = self.built.model
        return m.x0[node] + self.st.u[m.dof[node, :3]]

    def _ground_wrench(self) -> np.ndarray:
        """Wrench of the ground components on the airframe (frame; force, moment about the CG)."""
        m, st = self.built.model, self.st
        d = m.dof[self.built.body]
        return st.f_ext[d] - st.f_int[d] - st.inertia[d]

    def _prescribed(self, pose: BodyState) -> np.ndarray:
        """The body dofs' displacements that put it at pose (rotation as an increment on st.rot)."""
        m, st = self.built.model, self.st
        d = m.dof[self.built.body]
        q_new = pose.attitude @ self.pose.attitude.T
        dq = q_new @ st.rot[self.built.body].T
        w = np.zeros(3)
        rot_log(dq, w)
        out = np.empty(6)
        out[:3] = pose.position - m.x0[self.built.body]
        out[3:] = st.u[d[3:]] + w
        return out  # the body's six dofs were prescribed in order

    def run(self) -> ArrestResult:
        a = self.setup.arrest
        n_max = int(round(a["time_limit_s"] / self.dt))
        stride = max(1, int(round(a["log_interval_s"] / self.dt)))
        log = np.zeros((n_max // stride + 2, len(CHANNELS)))
        rows = 0
        t_engage, x_engage, v_engage, t_stop, outcome = None, None, None, None, "time limit"
        wrench = np.zeros(6)
        user = np.zeros(self.built.model.n_dof)
        snap = (max(1, int(round(self.snapshot_interval_s / self.dt))) if self.snapshot_interval_s else 0)
        # The hook beams' end forces at every step, for the quasi-static stress (a 10 ms sample, as the
        # snapshots keep, aliases the hook's ringing at hundreds of hertz into it).
        hook_ends = np.zeros((n_max, len(self.built.hook_beams), 7)) if self.built.hook is not None else None
        steps = 0
        wall0 = time.perf_counter()
        wall_engaged = None
        moved = False
        for k in range(n_max):
            if k % stride == 0:
                self._log_row(log[rows])
                rows += 1
                if self.on_log is not None:
                    self.on_log(self)
            if snap and k % snap == 0:
                self._snapshot()
            t = self.st.t[0]
            if user.size != self.built.model.n_dof:
                user = np.zeros(self.built.model.n_dof)
            if self.throat_force is not None:
                user[self.built.model.dof[self.built.hook.throat, :3]] = self.throat_force(t)
            if self.partitioned:
                pose = self.airframe(t, self.dt, wrench)
                self.solver.step(self.st, user, self._prescribed(pose))
                wrench = self._ground_wrench()
            else:
                force, moment = self.loads(t, self.body_state())
                d = self.built.model.dof[self.built.body]
                user[d[:3]], user[d[3:]] = force, moment
                self.solver.step(self.st, user)
            if hook_ends is not None:
                hook_ends[k] = self.st.beam_force[self.built.hook_beams]
            steps = k + 1
            body = self.body_state()
            g = self.built.group
            if t_engage is None:
                if g >= 0 and self.st.segment_capture_t[g] >= 0.0:
                    t_engage, x_engage = float(self.st.segment_capture_t[g]), float(body.position[0])
                    v_engage = float(np.linalg.norm(body.velocity))
                    wall_engaged = time.perf_counter()
                else:
                    xt = self._node_position(self.built.hook.throat)[0] if self.built.wire_index >= 0 else 0.0
                    if self.built.wire_index >= 0 and xt > self.setup.wires_x_m[self.built.wire_index] + PASSED_WIRE_M:
                        self._switch_wire(_wire_ahead(self.setup, xt, self.built.wire_index + 1))
                    if body.position[0] > self.landing_length_m:
                        outcome = "bolter"
                        break
                    if "wire" not in self.parts:  # a component run on a prescribed path: until it stops
                        moved = moved or body.velocity[0] >= a["stop_speed_mps"]
                        if moved and body.velocity[0] < a["stop_speed_mps"]:
                            t_stop, outcome = float(self.st.t[0]), "stopped"
                            break
            elif body.velocity[0] < a["stop_speed_mps"]:  # the run-out ends (the cable then pulls it back a little)
                t_stop, outcome = float(self.st.t[0]), "stopped"
                break
            if self.progress is not None and k % 500 == 0:
                self.progress(self.st.t[0], a["time_limit_s"])
        self._log_row(log[rows])
        rows += 1
        if snap:
            self._snapshot()
        wall = time.perf_counter() - (wall_engaged if wall_engaged is not None else wall0)
        summary = self._summary(log[:rows], t_engage, x_engage, v_engage, t_stop, outcome, wall)
        if hook_ends is not None and steps > 0:
            beams = beam_subset(self.built.model.beams, self.built.hook_beams)
            summary["max_hook_stress_quasi_static_MPa"] = quasi_static_stress_MPa(beams, hook_ends[:steps], self.dt)
        return ArrestResult(summary, log[:rows], self.setup, [seg.finish() for seg in self.snapshots])

    def _snapshot(self) -> None:
        """Keep the full state and the element forces now (a new segment when the model changed)."""
        if not self.snapshots or self.snapshots[-1].model is not self.built.model:
            bt = self.built
            self.snapshots.append(SnapshotSegment(bt.model, bt.wire_index, dict(bt.node_ranges)))
        self.snapshots[-1].add(self.st)

    def _log_row(self, out: np.ndarray) -> None:
        m, st, bt = self.built.model, self.st, self.built
        body = self.body_state()
        out[COL["t_s"]] = st.t[0]
        out[COL["x_m"]:COL["x_m"] + 3] = body.position
        out[COL["vx_mps"]:COL["vx_mps"] + 3] = body.velocity
        r = body.attitude
        out[COL["roll_rad"]] = math.atan2(r[2, 1], r[2, 2])
        out[COL["pitch_rad"]] = -math.asin(max(-1.0, min(1.0, r[2, 0])))
        out[COL["yaw_rad"]] = math.atan2(r[1, 0], r[0, 0])
        out[COL["p_rps"]:COL["p_rps"] + 3] = r.T @ body.angular_velocity
        hook_f = np.zeros(3)
        if bt.group >= 0:
            sc = m.segment_contacts
            lo, hi = sc.group_start[bt.group], sc.group_start[bt.group + 1]
            hook_f = st.segment_force[lo:hi].sum(axis=0)  # the cable's pull on the throat
        out[COL["hook_load_N"]] = np.linalg.norm(hook_f)
        out[COL["hook_fx_N"]:COL["hook_fx_N"] + 3] = hook_f
        if bt.wire is not None:
            xt = self._node_position(bt.hook.throat)
            out[COL["cable_left_N"]] = st.bar_force[self._pendant_bar(xt[1] - 3.5)]
            out[COL["cable_right_N"]] = st.bar_force[self._pendant_bar(xt[1] + 3.5)]
            out[COL["purchase_left_N"]], out[COL["purchase_right_N"]] = st.sheave_force[list(bt.wire.sheave_cables)]
            out[COL["payout_m"]] = -st.u[m.dof[bt.wire.crosshead, 0]]
        if bt.hook is not None:
            np.maximum(self.hook_stress_peak, st.beam_stress[bt.hook_beams], out=self.hook_stress_peak)
            out[COL["hook_stress_Pa"]] = st.beam_stress[bt.hook_beams].max()
            out[COL["hook_pitch_rad"]] = st.torsion_out[bt.hook.hold_down[0], 0]
            out[COL["hook_yaw_rad"]] = st.torsion_out[bt.hook.centring, 0]
            xt = self._node_position(bt.hook.throat)
            out[COL["throat_x_m"]], out[COL["throat_y_m"]], out[COL["throat_z_m"]] = xt
            out[COL["throat_vx_mps"]:COL["throat_vx_mps"] + 3] = st.v[m.dof[bt.hook.throat, :3]]
            out[COL["point_height_m"]] = -self._node_position(bt.hook.point)[2]
        for g, gp in bt.gears.items():
            tire, strut = st.tire_out[gp.tire], st.strut_out[gp.strut]
            out[COL[f"{g}_tire_N"]], out[COL[f"{g}_tire_long_N"]], out[COL[f"{g}_tire_lat_N"]] = tire[0], tire[1], tire[2]
            out[COL[f"{g}_stroke_m"]], out[COL[f"{g}_strut_N"]] = strut[0], strut[2]
            out[COL[f"{g}_gas_N"]], out[COL[f"{g}_oil_N"]] = strut[3], strut[4]
        for name, probe in bt.probes.items():
            probe.wrench(st, self.wrench_row)
            c = COL[f"{name}_on_airframe_fx_N"]
            out[c:c + 6] = self.wrench_row
        q = Rotation.from_matrix(r).as_quat()  # x, y, z, w
        out[COL["quat_w"]], out[COL["quat_x"]], out[COL["quat_y"]], out[COL["quat_z"]] = q[3], q[0], q[1], q[2]
        e = st.energy
        out[COL["energy_kinetic_J"]], out[COL["energy_stored_J"]] = e[E_KINETIC], e[E_STRAIN]
        out[COL["energy_dissipated_J"]], out[COL["energy_external_J"]] = e[E_DISSIPATED], e[E_EXTERNAL]
        out[COL["wire"]] = bt.wire_index + 1
        out[COL["engaged"]] = float(bt.group >= 0 and st.segment_capture_t[bt.group] >= 0.0)

    def _pendant_bar(self, y: float) -> int:
        """Index of the pendant bar spanning lateral position y (clamped to the pendant)."""
        m, w = self.built.model, self.built.wire
        ys = m.x0[w.pendant, 1]
        return w.pendant_bars[int(np.clip(np.searchsorted(ys, y) - 1, 0, len(ys) - 2))]

    def _summary(self, log, t_engage, x_engage, v_engage, t_stop, outcome, wall) -> dict:
        out = arrest_summary(log, t_engage, x_engage, v_engage, t_stop, outcome, wall, self.built.model.n_dof)
        out["mass_kg"] = self.setup.aircraft["mass"]["mass_kg"]
        # Peak von Mises stress along the hook, by part (paper Figs. 16-17: where it peaks).
        if self.built.hook is not None:
            out["hook_stress_by_part_MPa"] = {
                part: float(max(p for p, q in zip(self.hook_stress_peak, self.built.hook.beam_parts) if q == part) / 1e6)
                for part in ("y_frame", "shank", "point")}
        return out


@functools.lru_cache(maxsize=64)
def _butterworth(cutoff: float) -> tuple:
    """The 2nd-order Butterworth design at cutoff (fraction of Nyquist), made once per cutoff."""
    from scipy.signal import butter
    return butter(2, cutoff)


def lowpass(x: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass along x's first axis, sampled every dt [s] (the
    rigid-body response, as loads reports quote it)."""
    from scipy.signal import filtfilt
    if x.shape[0] < 16:
        return x
    bb, aa = _butterworth(cutoff_hz * 2.0 * dt)
    return filtfilt(bb, aa, x, axis=0)


ACCEL_CUTOFF_HZ = 10.0


def peak_stress_10hz_MPa(stress_Pa: np.ndarray, dt: float) -> float:
    """The largest hook stress [MPa] of a history sampled every dt [s], low-passed at ACCEL_CUTOFF_HZ.
    The stress law takes |N| and |M|, so a ringing hook's low-passed stress keeps the mean of its
    rectified ringing: quasi_static_stress_MPa is the stress of the low-passed loads."""
    return float(lowpass(stress_Pa, dt, ACCEL_CUTOFF_HZ).max() / 1e6)


def quasi_static_stress_MPa(beams, end_forces: np.ndarray, dt: float) -> float:
    """The largest stress [MPa] of the hook's beams (a BeamSet) under their local end forces
    end_forces (n, n_beams, 7) [N, N m] sampled every dt [s], each low-passed at ACCEL_CUTOFF_HZ
    first (zero phase): the stress of the quasi-static loads, the hook's ringing filtered out before
    the stress law rectifies it."""
    low = np.ascontiguousarray(lowpass(end_forces, dt, ACCEL_CUTOFF_HZ))
    return float(max(max_stress_Pa(beams, sample) for sample in low) / 1e6)


def arrest_summary(log, t_engage, x_engage, v_engage, t_stop, outcome, wall, dofs) -> dict:
    t = log[:, COL["t_s"]]
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    if t.size > 1:
        ax = lowpass(np.gradient(log[:, COL["vx_mps"]], t), dt, ACCEL_CUTOFF_HZ)
        az = lowpass(np.gradient(log[:, COL["vz_mps"]], t), dt, ACCEL_CUTOFF_HZ)
    else:  # a trap that ended on its first frame (a bolter from the handover): no accelerations
        ax = az = np.zeros(t.size)
    after = t >= (t_engage if t_engage is not None else t[0])
    engaged = t_engage is not None
    stop_x = log[-1, COL["x_m"]]
    e0 = log[np.argmax(after)] if engaged else log[0]
    e1 = log[-1]
    work_in = (e0[COL["energy_kinetic_J"]] + e1[COL["energy_external_J"]] - e0[COL["energy_external_J"]]
               + e0[COL["energy_stored_J"]])
    accounted = e1[COL["energy_kinetic_J"]] + e1[COL["energy_stored_J"]] + (
        e1[COL["energy_dissipated_J"]] - e0[COL["energy_dissipated_J"]])
    return {
        "outcome": outcome,
        "engaged": engaged,
        "wire": int(log[-1, COL["wire"]]) if engaged else None,
        "t_engage_s": t_engage,
        "t_stop_s": t_stop,
        "engage_to_stop_s": (t_stop - t_engage) if (engaged and t_stop is not None) else None,
        "engaging_speed_mps": v_engage,
        "peak_hook_load_kN": float(log[after, COL["hook_load_N"]].max() / 1e3) if engaged else 0.0,
        "peak_hook_load_10hz_kN": float(lowpass(log[:, COL["hook_load_N"]], dt, ACCEL_CUTOFF_HZ)[after].max() / 1e3)
        if engaged else 0.0,
        "stopping_distance_m": float(stop_x - x_engage) if engaged else None,
        "peak_decel_mps2": float(-ax[after].min()) if engaged else None,
        "peak_mlg_left_kN": float(log[:, COL["main_left_tire_N"]].max() / 1e3),
        "peak_mlg_right_kN": float(log[:, COL["main_right_tire_N"]].max() / 1e3),
        "peak_nlg_kN": float(log[:, COL["nose_tire_N"]].max() / 1e3),
        "max_hook_stress_MPa": float(log[:, COL["hook_stress_Pa"]].max() / 1e6),
        "max_hook_stress_10hz_MPa": peak_stress_10hz_MPa(log[:, COL["hook_stress_Pa"]], dt),
        "vertical_accel_range_mps2": [float(az.min()), float(az.max())],
        "energy_balance_error": float((work_in - accounted) / max(abs(e0[COL["energy_kinetic_J"]]), 1.0)),
        "wall_s": wall,
        "dofs": int(dofs),
    }
