"""The frozen full-order model and its preallocated mutable state (MuJoCo's model/data split).

Nodes carry 3 (translation) or 6 (translation + rotation) degrees of freedom; element sets are
structs of arrays. A ModelBuilder collects nodes, elements, boundary conditions and loads in Python
and `build()` freezes them into numpy arrays that the compiled kernels read. SI units; positions in
a fixed Cartesian frame (z down for problems with a deck, but any right-handed frame works).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from .elements.strut import STRUT_PARAMETERS
from .elements.tire import TIRE_PARAMETERS

# Energy slots in FEState.energy.
E_KINETIC, E_STRAIN, E_DISSIPATED, E_EXTERNAL = 0, 1, 2, 3
N_ENERGY = 4


class BarSet(NamedTuple):
    """Corotational two-node bars (trusses, wire rope): axial force N = EA (l - L0)/L0 + c dl/dt / L0."""
    nodes: np.ndarray         # (n, 2) int
    ea: np.ndarray            # (n,) N
    rest_length: np.ndarray   # (n,) m
    damping: np.ndarray       # (n,) N s: axial damping coefficient c (force c * strain rate)
    tension_only: np.ndarray  # (n,) bool: carries no compression (slack cable)
    damping_onset: np.ndarray  # (n,) strain over which a tension-only bar's damper engages


class SpringSet(NamedTuple):
    """Nonlinear spring-dampers along the line between two nodes (or a node and a fixed anchor);
    see elements/spring.py. Tables over the elongation delta = l - L0."""
    nodes: np.ndarray         # (n, 2) int; second node -1: anchored at `anchor`
    anchor: np.ndarray        # (n, 3) m
    rest_length: np.ndarray   # (n,) m
    table_x: np.ndarray       # (n, k) m, elongation grid (increasing)
    table_f: np.ndarray       # (n, k) N
    table_len: np.ndarray     # (n,) int, entries used
    damping: np.ndarray       # (n,) N (s/m)^p
    exponent: np.ndarray      # (n,) p >= 1
    damping_shape: np.ndarray  # (n, k) damping multiplier on the table's grid (held beyond it)
    shortening_ratio: np.ndarray  # (n,) damping multiplier while the spring shortens
    friction: np.ndarray      # (n,) N, dry friction force
    friction_velocity: np.ndarray  # (n,) m/s, its regularisation speed


class PlaneContactSet(NamedTuple):
    """Penalty contact of nodes with one moving plane, regularised Coulomb friction."""
    nodes: np.ndarray         # (n,) int
    stiffness: np.ndarray     # (n,) N/m
    damping: np.ndarray       # (n,) N s/m^2: Hunt-Crossley damping lam (force lam d dd/dt)
    friction: np.ndarray      # (n,) Coulomb coefficient
    slip_velocity: np.ndarray  # (n,) m/s, regularisation: full friction above about this slip speed
    onset: np.ndarray         # (n,) m, depth over which the penalty force starts quadratically
    offset: np.ndarray        # (n,) m, stand-off height above the plane at which contact starts


class SheaveCableSet(NamedTuple):
    """Cables from a node over a fixed sheave onto an unfolded below-deck line; elements/sheave_cable.py."""
    nodes: np.ndarray         # (n, 2) int: node above deck, first node on the line
    sheave: np.ndarray        # (n, 3) m, sheave point
    line_origin: np.ndarray   # (n, 3) m, the sheave's image on the line
    line_axis: np.ndarray     # (n, 3) unit direction of the line, away from the sheave
    ea: np.ndarray            # (n,) N
    rest_length: np.ndarray   # (n,) m
    damping: np.ndarray       # (n,) N s
    damping_onset: np.ndarray  # (n,) strain over which the damper engages


class StrutSet(NamedTuple):
    """Oleo-pneumatic struts between a rigid body and an axle node; see elements/strut.py."""
    nodes: np.ndarray         # (n, 2) int: body, axle
    par: np.ndarray           # (n, 18): elements/strut.py STRUT_PARAMETERS
    oil_stroke: np.ndarray    # (n, k) m, stroke grid of the orifice coefficient
    oil_coefficient: np.ndarray  # (n, k) N s^2/m^2, rho A_h^3 / (2 C_d^2 A_n(s)^2)
    oil_len: np.ndarray       # (n,) int entries used


class TireSet(NamedTuple):
    """Tires on the moving plane with the wheel's spin as a dof; see elements/tire.py."""
    nodes: np.ndarray         # (n, 2) int: axle node, spin node (its component 0 is the tread's arc length)
    par: np.ndarray           # (n, 8): elements/tire.py TIRE_PARAMETERS
    table_x: np.ndarray       # (n, k) m, radial deflection grid
    table_f: np.ndarray       # (n, k) N
    table_len: np.ndarray     # (n,) int


class TorsionSpringSet(NamedTuple):
    """Torsion spring-dampers about an axis between two 6-dof nodes; see elements/torsion_spring.py."""
    nodes: np.ndarray         # (n, 2) int
    axis: np.ndarray          # (n, 3) unit axis (global at the start, turning with node a)
    ref: np.ndarray           # (n, 3) unit reference direction normal to the axis
    table_x: np.ndarray       # (n, k) rad
    table_m: np.ndarray       # (n, k) N m
    table_len: np.ndarray     # (n,) int
    damping: np.ndarray       # (n,) N m s


class BeamSet(NamedTuple):
    """3D corotational beams between 6-dof nodes; see elements/beam.py."""
    nodes: np.ndarray         # (n, 2) int
    length: np.ndarray        # (n,) m, rest length
    ea: np.ndarray            # (n,) N
    gj: np.ndarray            # (n,) N m^2
    ei2: np.ndarray           # (n,) N m^2, bending about local axis 2
    ei3: np.ndarray           # (n,) N m^2, bending about local axis 3
    frame: np.ndarray         # (n, 3, 3) initial element frame: columns local axes 1 (chord), 2, 3
    area: np.ndarray          # (n,) m^2
    i2: np.ndarray            # (n,) m^4
    i3: np.ndarray            # (n,) m^4
    j: np.ndarray             # (n,) m^4, torsion constant
    c2: np.ndarray            # (n,) m, extreme fibre distance along local axis 2
    c3: np.ndarray            # (n,) m, along local axis 3
    exact_tangent: np.ndarray  # (n,) bool: full central-difference tangent, else the cheap one (elements/beam.py)


def beam_subset(beams: BeamSet, order) -> BeamSet:
    """The beams at indices `order` of a BeamSet, in that order (contiguous copies)."""
    return BeamSet(*(np.ascontiguousarray(getattr(beams, f)[order]) for f in BeamSet._fields))


class RigidBodySet(NamedTuple):
    """Rigid bodies on 6-dof nodes: rotational inertia about the node, body frame (elements/rigid_body.py)."""
    nodes: np.ndarray         # (n,) int
    inertia: np.ndarray       # (n, 3, 3) kg m^2


class JointSet(NamedTuple):
    """Penalty joints tying a node to a point of a rigid body: spherical, or revolute with an axis."""
    nodes: np.ndarray         # (n, 2) int: body node, joined node
    offset: np.ndarray        # (n, 3) m: joint point in the body frame
    stiffness: np.ndarray     # (n,) N/m
    damping: np.ndarray       # (n,) N s/m
    axis_body: np.ndarray     # (n, 3) revolute axis in the body frame
    axis_node: np.ndarray     # (n, 3) revolute axis in the joined node's frame
    axis_stiffness: np.ndarray  # (n,) N m: 0 for a spherical joint


class SegmentContactSet(NamedTuple):
    """Penalty contact of a node with a segment (a, b) of a cable; see elements/segment_contact.py."""
    nodes: np.ndarray         # (n, 3) int: node, segment end a, segment end b
    radius: np.ndarray        # (n,) m: contact when the node is closer than this to the segment
    stiffness: np.ndarray     # (n,) N/m
    damping: np.ndarray       # (n,) N s/m^2 (Hunt-Crossley)
    friction: np.ndarray      # (n,) Coulomb coefficient for sliding along the cable
    slip_velocity: np.ndarray  # (n,) m/s
    onset: np.ndarray         # (n,) m
    bar: np.ndarray           # (n,) int: the bar between the pair's segment ends (the rope a ring slides along), -1: none
    group_start: np.ndarray   # (n_groups + 1,) int: pairs of group g are group_start[g]:group_start[g + 1]
    group_capture: np.ndarray  # (n_groups,) bool: the group turns into a ring at first touch


class FEModel(NamedTuple):
    n_dof: int
    x0: np.ndarray            # (n_nodes, 3) reference positions
    dof: np.ndarray           # (n_nodes, 6) int global dof of each node component, -1 if absent
    mass: np.ndarray          # (n_dof,) lumped mass (kg, kg m^2 for rotations)
    free: np.ndarray          # (n_free,) int: unknown dofs
    free_index: np.ndarray    # (n_dof,) int: position in `free` after reordering, -1 if constrained
    band: int                 # half bandwidth of the reordered free-dof matrix
    bars: BarSet
    springs: SpringSet
    contacts: PlaneContactSet
    segment_contacts: SegmentContactSet
    beams: BeamSet
    rigid: RigidBodySet
    joints: JointSet
    sheave_cables: SheaveCableSet
    struts: StrutSet
    tires: TireSet
    torsion_springs: TorsionSpringSet
    gravity: np.ndarray       # (3,) m/s^2
    load_times: np.ndarray    # (nt,) s
    load_dofs: np.ndarray     # (nl,) int
    load_values: np.ndarray   # (nt, nl) N: piecewise-linear in time, held beyond the table
    pres_times: np.ndarray    # (mt,) s
    pres_dofs: np.ndarray     # (np,) int
    pres_values: np.ndarray   # (mt, np) m: prescribed displacements, piecewise linear


class FEState(NamedTuple):
    t: np.ndarray             # (1,) s
    u: np.ndarray             # (n_dof,) displacement
    v: np.ndarray             # (n_dof,) velocity
    a: np.ndarray             # (n_dof,) acceleration
    f_int: np.ndarray         # (n_dof,) internal force (elastic + damping + contact) at t
    f_ext: np.ndarray         # (n_dof,) external force at t (loads + gravity + user loads)
    f_user: np.ndarray        # (n_dof,) user load for the step being taken (the external-load seam)
    bar_force: np.ndarray     # (n_bars,) N axial force
    spring_force: np.ndarray  # (n_springs,) N
    contact_force: np.ndarray  # (n_contacts, 3) N on the node
    segment_force: np.ndarray  # (n_segment_contacts, 3) N on the node
    sheave_force: np.ndarray  # (n_sheave_cables,) N tension
    segment_capture_t: np.ndarray  # (n_groups,) s, time each segment-contact group captured its node, -1 before
    bar_rest: np.ndarray      # (n_bars,) m: each bar's rest length (as built; a captured rope's move as it slides through its ring)
    strut_out: np.ndarray     # (n_struts, 6) stroke m, rate m/s, axial, gas, oil, friction force N
    tire_out: np.ndarray      # (n_tires, 5) normal, longitudinal, lateral force N, deflection m, slip m/s
    torsion_out: np.ndarray   # (n_torsion, 2) angle rad, moment N m
    beam_force: np.ndarray    # (n_beams, 7) local: axial N, end i moments (3), end j moments (3)
    beam_stress: np.ndarray   # (n_beams,) Pa, von Mises at the extreme fibre
    rot: np.ndarray           # (n_nodes, 3, 3) rotation of each 6-dof node at the start of the step
    inertia: np.ndarray       # (n_dof,) rigid bodies' inertial moments J_s alpha + omega x J_s omega
    inertia_n: np.ndarray     # (n_dof,) the same at the start of the step
    inertia_scale: np.ndarray  # (n_dof,) size of the inertial terms, for the convergence test
    plane: np.ndarray         # (9,) plane point, unit normal (pointing out of the body side), velocity
    energy: np.ndarray        # (N_ENERGY,) J: kinetic, strain, dissipated, work of external loads
    power: np.ndarray         # (3,) W at t: dissipated, delivered by the moving plane, by prescribed motion
    iterations: np.ndarray    # (1,) int Newton iterations of the last step
    residual: np.ndarray      # (1,) residual norm of the last iteration
    # Work arrays (preallocated).
    u_n: np.ndarray
    v_n: np.ndarray
    a_n: np.ndarray
    f_int_n: np.ndarray
    f_ext_n: np.ndarray
    r: np.ndarray             # (n_dof,) scratch residual (line search)
    rhs: np.ndarray           # (n_free,) reordered right-hand side / solution
    matrix: np.ndarray        # (2 band + 1, n_free) band storage: A[band + i - j, j] = a_ij
    load_row: np.ndarray      # (n_loads,) scratch
    pres_row: np.ndarray      # (n_prescribed,) scratch
    pres_user: np.ndarray     # (n_prescribed,) prescribed displacements at the step's end, from the user
    pres_from_user: np.ndarray  # (1,) int: 1 -> the next steps take pres_user instead of the tables
    scratch: np.ndarray       # (12,) scratch for element kernels
    blk: np.ndarray           # (3, 3) scratch for element kernels
    pair_work: np.ndarray     # (48,) scratch for node-segment contact
    beam_work: np.ndarray     # (12, 3, 3) scratch for beams
    beam_vec: np.ndarray      # (40,) scratch for beams
    beam_q: np.ndarray        # (12,) scratch for beams
    beam_fa: np.ndarray       # (12,) scratch for beams
    beam_fb: np.ndarray       # (12,) scratch for beams
    beam_jac: np.ndarray      # (7, 12) scratch for beams: deformation Jacobian
    rigid_work: np.ndarray    # (12, 3, 3) scratch for rigid bodies and joints
    rigid_vec: np.ndarray     # (24,) scratch for rigid bodies and joints
    elem_work: np.ndarray     # (64,) scratch for struts and tires
    elem_rot: np.ndarray      # (4, 3, 3) scratch for struts and torsion springs


@dataclass
class ModelBuilder:
    """Collects a model in Python; `build()` returns the frozen FEModel."""

    nodes: list = field(default_factory=list)
    node_ndof: list = field(default_factory=list)
    node_mass: list = field(default_factory=list)
    fixed: set = field(default_factory=set)
    bars: list = field(default_factory=list)
    springs: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    segment_contacts: list = field(default_factory=list)
    beams: list = field(default_factory=list)
    rigid: list = field(default_factory=list)
    joints: list = field(default_factory=list)
    sheave_cables: list = field(default_factory=list)
    struts: list = field(default_factory=list)
    tires: list = field(default_factory=list)
    torsion_springs: list = field(default_factory=list)
    segment_groups: list = field(default_factory=list)
    loads: list = field(default_factory=list)
    prescribed: list = field(default_factory=list)
    gravity: tuple = (0.0, 0.0, 0.0)

    def add_node(self, xyz, ndof: int = 3, mass: float = 0.0) -> int:
        if ndof not in (3, 6):
            raise ValueError(f"node ndof must be 3 or 6, got {ndof}")
        self.nodes.append(np.asarray(xyz, dtype=float))
        self.node_ndof.append(ndof)
        self.node_mass.append(np.zeros(6))
        self.add_mass(len(self.nodes) - 1, mass)
        return len(self.nodes) - 1

    def add_mass(self, node: int, mass: float, rotary=(0.0, 0.0, 0.0)) -> None:
        """Lumped translational mass [kg] and rotary inertia [kg m^2] (6-dof nodes) at a node."""
        self.node_mass[node][:3] += mass
        self.node_mass[node][3:] += rotary

    def fix(self, node: int, components=(0, 1, 2)) -> None:
        for c in components:
            self._check_component(node, c)
            self.fixed.add((node, c))

    def prescribe(self, node: int, component: int, times, values) -> None:
        """Prescribed displacement of one component, piecewise linear in time [s] -> [m]."""
        self._check_component(node, component)
        self.prescribed.append((node, component, np.asarray(times, float), np.asarray(values, float)))

    def load(self, node: int, component: int, times, values) -> None:
        """External force [N] on one component, piecewise linear in time, held beyond the table."""
        self._check_component(node, component)
        self.loads.append((node, component, np.asarray(times, float), np.asarray(values, float)))

    def add_bar(self, i: int, j: int, ea: float, mass_per_length: float = 0.0, damping: float = 0.0,
                tension_only: bool = False, rest_length: float | None = None, damping_onset: float = 1e-5) -> int:
        """Corotational bar between nodes i and j; mass lumped half to each end. EA [N], damping c [N s]
        (axial force c x strain rate), damping_onset: strain over which a tension-only bar's damper
        engages."""
        if ea <= 0 or damping < 0 or mass_per_length < 0 or damping_onset <= 0:
            raise ValueError(f"bar {len(self.bars)}: EA and damping_onset must be positive, damping and "
                             "mass per length non-negative")
        length = float(np.linalg.norm(self.nodes[j] - self.nodes[i]))
        l0 = length if rest_length is None else rest_length
        if l0 <= 0.0:
            raise ValueError(f"bar {len(self.bars)}: rest length must be positive, got {l0}")
        self.bars.append((i, j, ea, l0, damping, tension_only, damping_onset))
        self.add_mass(i, 0.5 * mass_per_length * length)
        self.add_mass(j, 0.5 * mass_per_length * length)
        return len(self.bars) - 1

    def add_beam(self, i: int, j: int, youngs: float, shear: float, area: float, i2: float, i3: float,
                 torsion: float, c2: float, c3: float, axis2=(0.0, 0.0, 1.0), mass_per_length: float = 0.0,
                 rotary_per_length: float = 0.0, exact_tangent: bool = True) -> int:
        """Corotational beam between 6-dof nodes i and j. Section: area [m^2], second moments i2, i3 about
        the local axes 2, 3 [m^4], torsion constant [m^4], extreme fibre distances c2, c3 [m]; axis2: a
        direction giving local axis 2 (made normal to the chord). Mass lumped half to each end, with
        rotary inertia rotary_per_length x L / 2 [kg m] on each rotation."""
        if self.node_ndof[i] != 6 or self.node_ndof[j] != 6:
            raise ValueError(f"beam {len(self.beams)}: both nodes need 6 dofs")
        chord = self.nodes[j] - self.nodes[i]
        length = float(np.linalg.norm(chord))
        if length <= 0 or min(youngs, shear, area, i2, i3, torsion, c2, c3) <= 0:
            raise ValueError(f"beam {len(self.beams)}: length, moduli and section properties must be positive")
        e1 = chord / length
        e2 = np.asarray(axis2, float) - np.dot(axis2, e1) * e1
        if np.linalg.norm(e2) < 1e-9:
            raise ValueError(f"beam {len(self.beams)}: axis2 {axis2} is parallel to the beam")
        e2 /= np.linalg.norm(e2)
        frame = np.column_stack([e1, e2, np.cross(e1, e2)])
        self.beams.append((i, j, length, youngs * area, shear * torsion, youngs * i2, youngs * i3, frame,
                           area, i2, i3, torsion, c2, c3, exact_tangent))
        for n in (i, j):
            self.add_mass(n, 0.5 * mass_per_length * length, (0.5 * rotary_per_length * length,) * 3)
        return len(self.beams) - 1

    def add_rigid_body(self, node: int, mass: float, inertia) -> int:
        """Make a 6-dof node a rigid body: mass [kg] and inertia tensor about the node [kg m^2], in the
        body frame (aligned with the global axes at the start)."""
        if self.node_ndof[node] != 6:
            raise ValueError(f"rigid body: node {node} needs 6 dofs")
        inertia = np.asarray(inertia, float)
        if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T) or np.linalg.eigvalsh(inertia).min() <= 0:
            raise ValueError("rigid body: inertia must be a symmetric positive-definite 3x3 tensor")
        self.add_mass(node, mass)
        self.rigid.append((node, inertia))
        return len(self.rigid) - 1

    def add_joint(self, body: int, node: int, stiffness: float, damping: float = 0.0, axis=None,
                  axis_stiffness: float = 0.0) -> int:
        """Penalty joint holding `node` at its present position relative to rigid body `body`: spherical,
        or revolute about `axis` (global, at the start) when axis_stiffness > 0 (node then needs 6 dofs)."""
        if not any(r[0] == body for r in self.rigid):
            raise ValueError(f"joint: node {body} is not a rigid body")
        if stiffness <= 0 or damping < 0 or axis_stiffness < 0:
            raise ValueError("joint: stiffness must be positive, damping and axis stiffness non-negative")
        a = np.zeros(3) if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
        if axis_stiffness > 0 and (axis is None or self.node_ndof[node] != 6):
            raise ValueError("revolute joint: give an axis, and a 6-dof node")
        self.joints.append((body, node, self.nodes[node] - self.nodes[body], stiffness, damping, a, a, axis_stiffness))
        return len(self.joints) - 1

    def add_spring(self, i: int, j: int | None, elongation, force, damping: float = 0.0,
                   exponent: float = 1.0, anchor=None, rest_length: float | None = None, damping_shape=None,
                   shortening_ratio: float = 1.0, friction: float = 0.0, friction_velocity: float = 0.01) -> int:
        """Spring-damper between nodes i and j (or node i and a fixed anchor point): force table over
        elongation [m -> N], damping [N (s/m)^p] times damping_shape on the same grid, exponent p,
        damping multiplier while shortening, dry friction [N] regularised over friction_velocity [m/s]."""
        other = np.asarray(anchor, float) if j is None else self.nodes[j]
        l0 = float(np.linalg.norm(other - self.nodes[i])) if rest_length is None else rest_length
        x = _table_grid(elongation, force, f"spring {len(self.springs)}")
        shape = np.ones(x.size) if damping_shape is None else np.asarray(damping_shape, float)
        if shape.shape != x.shape or np.any(shape < 0):
            raise ValueError(f"spring {len(self.springs)}: damping_shape needs one non-negative value per elongation")
        if damping < 0 or exponent < 1 or shortening_ratio < 0 or friction < 0 or friction_velocity <= 0:
            raise ValueError(f"spring {len(self.springs)}: damping, shortening ratio and friction must be "
                             "non-negative, exponent >= 1, friction velocity positive")
        self.springs.append((i, -1 if j is None else j, other if j is None else np.zeros(3), l0, x,
                             np.asarray(force, float), damping, exponent, shape, shortening_ratio, friction,
                             friction_velocity))
        return len(self.springs) - 1

    def add_sheave_cable(self, i: int, j: int, sheave, line_origin, line_axis, ea: float, damping: float = 0.0,
                         damping_onset: float = 1e-5) -> int:
        """Tension-only cable from node i over the fixed point `sheave` [m] to node j on the unfolded
        line from `line_origin` along `line_axis`; rest length as built. EA [N], damping [N s]."""
        a = np.asarray(line_axis, float) / np.linalg.norm(line_axis)
        length = float(np.linalg.norm(self.nodes[i] - np.asarray(sheave, float))
                       + np.dot(a, self.nodes[j] - np.asarray(line_origin, float)))
        if ea <= 0 or damping < 0 or damping_onset <= 0 or length <= 0:
            raise ValueError(f"sheave cable {len(self.sheave_cables)}: EA, damping onset and length must be "
                             "positive, damping non-negative")
        self.sheave_cables.append((i, j, np.asarray(sheave, float), np.asarray(line_origin, float), a, ea, length,
                                   damping, damping_onset))
        return len(self.sheave_cables) - 1

    def add_strut(self, body: int, axle: int, top, stroke: float, gas_preload: float, gas_length: float,
                  gas_exponent: float, oil_stroke, oil_coefficient, rebound_ratio: float = 1.0,
                  seal_friction: float = 0.0, bearing_friction: float = 0.0, friction_velocity: float = 0.01,
                  lateral_stiffness: float = 1e9, lateral_damping: float = 0.0, stop_stiffness: float = 1e8) -> int:
        """Oleo-pneumatic strut from the point `top` [m, global] of rigid body `body` to the axle node,
        fully extended as built (elements/strut.py gives the law and the units)."""
        if not any(r[0] == body for r in self.rigid):
            raise ValueError(f"strut: node {body} is not a rigid body")
        axis = self.nodes[axle] - np.asarray(top, float)
        length = float(np.linalg.norm(axis))
        xs = _table_grid(oil_stroke, oil_coefficient, f"strut {len(self.struts)} oil table")
        if length <= 0 or min(stroke, gas_preload, gas_length, friction_velocity, stop_stiffness) <= 0 or \
                gas_exponent < 1 or gas_length <= stroke or np.any(np.asarray(oil_coefficient) < 0):
            raise ValueError(f"strut {len(self.struts)}: length, stroke, gas preload, gas length (> stroke), "
                             "friction velocity and stop stiffness must be positive, gas exponent >= 1, oil "
                             "coefficients non-negative")
        self.struts.append((body, axle, np.asarray(top, float) - self.nodes[body], axis / length, length, stroke,
                            gas_preload, gas_length, gas_exponent, xs, np.asarray(oil_coefficient, float),
                            rebound_ratio, seal_friction, bearing_friction, friction_velocity, lateral_stiffness,
                            lateral_damping, stop_stiffness))
        return len(self.struts) - 1

    def add_tire(self, axle: int, radius: float, spin_inertia: float, deflection, force, damping: float = 0.0,
                 damping_onset: float = 0.005, friction: float = 0.0, slip_velocity: float = 0.05,
                 roll_axis=(1.0, 0.0, 0.0)) -> int:
        """Tire on the axle node against the moving plane: radius [m], wheel spin inertia [kg m^2]
        (a spin node is added), radial force table deflection [m] -> force [N], damping [N s/m]."""
        if radius <= 0 or spin_inertia <= 0 or damping < 0 or damping_onset <= 0 or friction < 0 or slip_velocity <= 0:
            raise ValueError(f"tire {len(self.tires)}: radius, spin inertia, damping onset and slip velocity "
                             "must be positive, damping and friction non-negative")
        xs = _table_grid(deflection, force, f"tire {len(self.tires)}")
        spin = self.add_node(self.nodes[axle], 3, spin_inertia / radius ** 2)
        self.fix(spin, (1, 2))
        self.tires.append((axle, spin, radius, xs, np.asarray(force, float), damping, damping_onset, friction,
                           slip_velocity, np.asarray(roll_axis, float) / np.linalg.norm(roll_axis)))
        return len(self.tires) - 1

    def add_torsion_spring(self, a: int, b: int, axis, ref, angle, moment, damping: float = 0.0) -> int:
        """Torsion spring-damper about `axis` (global, turning with node a) between 6-dof nodes a and b:
        moment table over the relative angle [rad -> N m], damping [N m s]; ref: a direction normal to
        the axis from which the angle is measured (zero as built)."""
        if self.node_ndof[a] != 6 or self.node_ndof[b] != 6:
            raise ValueError(f"torsion spring {len(self.torsion_springs)}: both nodes need 6 dofs")
        ax = np.asarray(axis, float) / np.linalg.norm(axis)
        rf = np.asarray(ref, float) - np.dot(ref, ax) * ax
        if np.linalg.norm(rf) < 1e-9 or damping < 0:
            raise ValueError(f"torsion spring {len(self.torsion_springs)}: ref must not be along the axis, "
                             "damping non-negative")
        xs = _table_grid(angle, moment, f"torsion spring {len(self.torsion_springs)}")
        self.torsion_springs.append((a, b, ax, rf / np.linalg.norm(rf), xs, np.asarray(moment, float), damping))
        return len(self.torsion_springs) - 1

    def add_plane_contact(self, node: int, stiffness: float, damping: float = 0.0, friction: float = 0.0,
                          slip_velocity: float = 0.01, onset: float = 1e-4, offset: float = 0.0) -> int:
        """Contact of a node with the moving plane: penalty stiffness [N/m], Hunt-Crossley damping
        [N s/m^2], Coulomb friction coefficient, slip speed [m/s], onset depth [m], stand-off [m]."""
        if stiffness <= 0 or onset <= 0 or slip_velocity <= 0 or damping < 0 or friction < 0:
            raise ValueError("plane contact: stiffness, onset and slip velocity must be positive, "
                             "damping and friction non-negative")
        self.contacts.append((node, stiffness, damping, friction, slip_velocity, onset, offset))
        return len(self.contacts) - 1

    def add_segment_contact(self, node: int, a: int, b: int, radius: float, stiffness: float,
                            damping: float = 0.0, friction: float = 0.0, slip_velocity: float = 0.01,
                            onset: float = 1e-4, _group: bool = False, _bar: int = -1) -> int:
        """Contact of a node with the segment between nodes a and b (contact radius [m], penalty
        stiffness [N/m], Hunt-Crossley damping [N s/m^2], friction along the segment), a group of its own."""
        if not _group:
            self.segment_groups.append(False)
        if radius <= 0 or stiffness <= 0 or onset <= 0 or slip_velocity <= 0 or damping < 0 or friction < 0:
            raise ValueError("segment contact: radius, stiffness, onset and slip velocity must be positive, "
                             "damping and friction non-negative")
        if len({node, a, b}) != 3:
            raise ValueError(f"segment contact: node {node} and segment ({a}, {b}) must be three distinct nodes")
        self.segment_contacts.append((node, a, b, radius, stiffness, damping, friction, slip_velocity, onset,
                                      len(self.segment_groups) - 1, _bar))
        return len(self.segment_contacts) - 1

    def add_cable_contact(self, node: int, cable_nodes, radius: float, stiffness: float, capture: bool = False,
                          cable_bars=None, **kw) -> int:
        """Contact of a node with a cable given as its node sequence (one group: the closest segment
        acts); capture: the cable is held in a ring of the contact radius once it touches (a hook
        throat). cable_bars: the bars between consecutive cable nodes; with them, a captured cable
        slides through the ring under the capstan law (elements/segment_contact.py update_slides).
        Returns the group's index."""
        if cable_bars is not None:
            if len(cable_bars) != len(cable_nodes) - 1:
                raise ValueError(f"cable contact: {len(cable_bars)} cable bars for {len(cable_nodes)} nodes "
                                 f"(one bar between each two consecutive nodes)")
            for k, (a, b) in zip(cable_bars, zip(cable_nodes[:-1], cable_nodes[1:])):
                if {int(self.bars[k][0]), int(self.bars[k][1])} != {int(a), int(b)}:
                    raise ValueError(f"cable contact: bar {k} does not join cable nodes {a} and {b}")
        self.segment_groups.append(bool(capture))
        bars = cable_bars if cable_bars is not None else [-1] * (len(cable_nodes) - 1)
        for (a, b), bar in zip(zip(cable_nodes[:-1], cable_nodes[1:]), bars):
            self.add_segment_contact(node, a, b, radius, stiffness, _group=True, _bar=int(bar), **kw)
        return len(self.segment_groups) - 1

    def _check_component(self, node: int, c: int) -> None:
        if not 0 <= node < len(self.nodes):
            raise ValueError(f"no node {node}")
        if not 0 <= c < self.node_ndof[node]:
            raise ValueError(f"node {node} has {self.node_ndof[node]} dofs, no component {c}")

    def build(self) -> FEModel:
        n_nodes = len(self.nodes)
        dof = -np.ones((n_nodes, 6), dtype=np.int64)
        n = 0
        for k, nd in enumerate(self.node_ndof):
            dof[k, :nd] = np.arange(n, n + nd)
            n += nd
        mass = np.zeros(n)
        for k, m in enumerate(self.node_mass):
            for c in range(self.node_ndof[k]):
                mass[dof[k, c]] = m[c]

        def stack(items, k, dtype=float, shape=(0,)):
            return np.array([it[k] for it in items], dtype=dtype) if items else np.zeros(shape, dtype)

        bars = BarSet(stack(self.bars, slice(0, 2), np.int64, (0, 2)), stack(self.bars, 2), stack(self.bars, 3),
                      stack(self.bars, 4), stack(self.bars, 5, bool), stack(self.bars, 6))
        kmax = max([len(s[4]) for s in self.springs], default=2)
        tx, tf = np.zeros((len(self.springs), kmax)), np.zeros((len(self.springs), kmax))
        for m, s in enumerate(self.springs):
            tx[m, : len(s[4])], tf[m, : len(s[5])] = s[4], s[5]
        springs = SpringSet(stack(self.springs, slice(0, 2), np.int64, (0, 2)),
                            np.array([s[2] for s in self.springs]).reshape(-1, 3), stack(self.springs, 3),
                            tx, tf, np.array([len(s[4]) for s in self.springs], dtype=np.int64),
                            stack(self.springs, 6), stack(self.springs, 7), _padded([s[8] for s in self.springs], kmax),
                            *(stack(self.springs, k) for k in range(9, 12)))
        contacts = PlaneContactSet(stack(self.contacts, 0, np.int64), *(stack(self.contacts, k) for k in range(1, 7)))
        sc = self.segment_contacts
        groups = np.array([p[9] for p in sc], dtype=np.int64)
        if np.any(np.diff(groups) < 0):
            raise ValueError("segment contacts: the pairs of a group must be added together")
        group_start = np.searchsorted(groups, np.arange(len(self.segment_groups) + 1)).astype(np.int64)
        segment_contacts = SegmentContactSet(stack(sc, slice(0, 3), np.int64, (0, 3)), *(stack(sc, k) for k in range(3, 9)),
                                             stack(sc, 10, np.int64), group_start, np.array(self.segment_groups, dtype=bool))
        sh = self.sheave_cables
        sheave_cables = SheaveCableSet(stack(sh, slice(0, 2), np.int64, (0, 2)),
                                       *(np.array([c[k] for c in sh]).reshape(-1, 3) for k in (2, 3, 4)),
                                       *(stack(sh, k) for k in range(5, 9)))
        su = self.struts
        koil = max([len(t[9]) for t in su], default=2)
        par = np.array([[*t[2], *t[3], *t[4:9], *t[11:18]] for t in su], float).reshape(-1, len(STRUT_PARAMETERS))
        struts = StrutSet(stack(su, slice(0, 2), np.int64, (0, 2)), par, _padded([t[9] for t in su], koil, extend=True),
                          _padded([t[10] for t in su], koil), np.array([len(t[9]) for t in su], dtype=np.int64))
        tr = self.tires
        ktire = max([len(t[3]) for t in tr], default=2)
        tire_par = np.array([[t[2], *t[5:9], *t[9]] for t in tr], float).reshape(-1, len(TIRE_PARAMETERS))
        tires = TireSet(stack(tr, slice(0, 2), np.int64, (0, 2)), tire_par, _padded([t[3] for t in tr], ktire, extend=True),
                        _padded([t[4] for t in tr], ktire), np.array([len(t[3]) for t in tr], dtype=np.int64))
        ts = self.torsion_springs
        ktor = max([len(t[4]) for t in ts], default=2)
        torsion = TorsionSpringSet(stack(ts, slice(0, 2), np.int64, (0, 2)), np.array([t[2] for t in ts]).reshape(-1, 3),
                                   np.array([t[3] for t in ts]).reshape(-1, 3), _padded([t[4] for t in ts], ktor, extend=True),
                                   _padded([t[5] for t in ts], ktor), np.array([len(t[4]) for t in ts], dtype=np.int64),
                                   stack(ts, 6))
        bm = self.beams
        beams = BeamSet(stack(bm, slice(0, 2), np.int64, (0, 2)), *(stack(bm, k) for k in range(2, 7)),
                        np.array([b[7] for b in bm]).reshape(-1, 3, 3), *(stack(bm, k) for k in range(8, 14)),
                        stack(bm, 14, bool))
        rigid = RigidBodySet(np.array([r[0] for r in self.rigid], dtype=np.int64),
                             np.array([r[1] for r in self.rigid]).reshape(-1, 3, 3))
        jt = self.joints
        joints = JointSet(stack(jt, slice(0, 2), np.int64, (0, 2)), np.array([j[2] for j in jt]).reshape(-1, 3),
                          stack(jt, 3), stack(jt, 4), np.array([j[5] for j in jt]).reshape(-1, 3),
                          np.array([j[6] for j in jt]).reshape(-1, 3), stack(jt, 7))
        load_times, load_dofs, load_values = _merge_tables([(dof[k, c], t, v) for k, c, t, v in self.loads])
        pres_times, pres_dofs, pres_values = _merge_tables([(dof[k, c], t, v) for k, c, t, v in self.prescribed])
        constrained = {int(dof[k, c]) for k, c in self.fixed} | {int(dof[k, c]) for k, c, *_ in self.prescribed}
        free, free_index, band = free_ordering(dof, constrained, (bars, springs, segment_contacts, beams, joints,
                                                                  sheave_cables, struts, tires, torsion))
        return FEModel(n, np.array(self.nodes).reshape(-1, 3), dof, mass, free, free_index, band, bars, springs,
                       contacts, segment_contacts, beams, rigid, joints, sheave_cables, struts, tires, torsion, np.asarray(self.gravity, float),
                       load_times, load_dofs, load_values,
                       pres_times, pres_dofs, pres_values)


def free_ordering(dof: np.ndarray, constrained: set, element_sets) -> tuple[np.ndarray, np.ndarray, int]:
    """The free dofs reordered by reverse Cuthill-McKee for a narrow band: (free, free_index, half
    band). Every pair of nodes of an element (the columns of its set's `nodes`; -1 is an anchor) is
    coupled, and so are the dofs of each node."""
    n = int(dof.max()) + 1 if dof.size else 0
    free = np.array([d for d in range(n) if d not in constrained], dtype=np.int64)
    rows, cols = [], []
    for k in range(dof.shape[0]):
        ds = dof[k][dof[k] >= 0]
        rows += [a for a in ds for _ in ds]
        cols += [b for _ in ds for b in ds]
    for elements in element_sets:
        nodes = elements.nodes
        for a in range(nodes.shape[1]):
            for b in range(a + 1, nodes.shape[1]):
                for i, j in nodes[:, [a, b]]:
                    if i < 0 or j < 0:
                        continue
                    di, dj = dof[i][dof[i] >= 0], dof[j][dof[j] >= 0]
                    rows += [x for x in di for _ in dj] + [y for _ in di for y in dj]
                    cols += [y for _ in di for y in dj] + [x for x in di for _ in dj]
    graph = scipy.sparse.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))[free][:, free]
    order = scipy.sparse.csgraph.reverse_cuthill_mckee(graph.tocsr(), symmetric_mode=True)
    free = free[order]
    free_index = -np.ones(n, dtype=np.int64)
    free_index[free] = np.arange(free.size)
    coo = graph[order][:, order].tocoo()
    return free, free_index, int(np.max(np.abs(coo.row - coo.col))) if coo.nnz else 0


def _table_grid(x, y, what: str) -> np.ndarray:
    x = np.asarray(x, float)
    if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0) or np.shape(y) != x.shape:
        raise ValueError(f"{what}: the table needs a strictly increasing grid of at least 2 points and one value per point")
    return x


def _padded(rows, width: int, extend: bool = False) -> np.ndarray:
    """Rows of different lengths in one (n, width) array; a grid (extend) continues past its end."""
    out = np.zeros((len(rows), width))
    for m, r in enumerate(rows):
        out[m, : len(r)] = r
        if extend and len(r) < width:
            out[m, len(r):] = r[-1] + np.arange(1, width - len(r) + 1)
    return out


def _merge_tables(items):
    """One time grid for several piecewise-linear signals (dof, times, values)."""
    if not items:
        return np.zeros(1), np.zeros(0, np.int64), np.zeros((1, 0))
    grid = np.unique(np.concatenate([t for _, t, _ in items]))
    values = np.column_stack([np.interp(grid, t, v) for _, t, v in items])
    return grid, np.array([d for d, _, _ in items], dtype=np.int64), values


def new_state(model: FEModel) -> FEState:
    n, nf = model.n_dof, model.free.size
    z = lambda: np.zeros(n)  # noqa: E731
    return FEState(
        t=np.zeros(1), u=z(), v=z(), a=z(), f_int=z(), f_ext=z(), f_user=z(),
        bar_force=np.zeros(model.bars.ea.size), spring_force=np.zeros(model.springs.damping.size),
        contact_force=np.zeros((model.contacts.nodes.size, 3)),
        segment_force=np.zeros((model.segment_contacts.radius.size, 3)),
        sheave_force=np.zeros(model.sheave_cables.ea.size),
        segment_capture_t=-np.ones(model.segment_contacts.group_capture.size),
        bar_rest=model.bars.rest_length.copy(),
        strut_out=np.zeros((model.struts.nodes.shape[0], 6)), tire_out=np.zeros((model.tires.nodes.shape[0], 5)),
        torsion_out=np.zeros((model.torsion_springs.damping.size, 2)),
        beam_force=np.zeros((model.beams.length.size, 7)), beam_stress=np.zeros(model.beams.length.size),
        rot=np.tile(np.eye(3), (model.x0.shape[0], 1, 1)), inertia=z(), inertia_n=z(), inertia_scale=z(),
        plane=np.array([0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0]),
        energy=np.zeros(N_ENERGY), power=np.zeros(3), iterations=np.zeros(1, np.int64), residual=np.zeros(1),
        u_n=z(), v_n=z(), a_n=z(), f_int_n=z(), f_ext_n=z(), r=z(), rhs=np.zeros(nf),
        matrix=np.zeros((2 * model.band + 1, nf)), load_row=np.zeros(model.load_dofs.size),
        pres_row=np.zeros(model.pres_dofs.size), pres_user=np.zeros(model.pres_dofs.size),
        pres_from_user=np.zeros(1, np.int64), scratch=np.zeros(12), blk=np.zeros((3, 3)),
        pair_work=np.zeros(48), beam_work=np.zeros((12, 3, 3)), beam_vec=np.zeros(40),
        beam_q=np.zeros(12), beam_fa=np.zeros(12), beam_fb=np.zeros(12), beam_jac=np.zeros((7, 12)),
        rigid_work=np.zeros((12, 3, 3)), rigid_vec=np.zeros(24), elem_work=np.zeros(64),
        elem_rot=np.zeros((4, 3, 3)),
    )


def transfer_state(src: FEState, dst_model: FEModel, n_nodes: int) -> FEState:
    """A state for dst_model that continues src on the first n_nodes nodes (same nodes and dofs in
    both models: a model rebuilt with other parts after them); the other nodes start at rest as built.
    Time, energies and the moving plane carry over."""
    dst = new_state(dst_model)
    n = int(dst_model.dof[n_nodes - 1].max()) + 1
    for name in ("u", "u_n", "v", "a", "f_user", "inertia", "inertia_scale"):
        getattr(dst, name)[:n] = getattr(src, name)[:n]
    dst.rot[:n_nodes] = src.rot[:n_nodes]
    for name in ("t", "plane", "energy", "power"):
        getattr(dst, name)[:] = getattr(src, name)
    return dst
