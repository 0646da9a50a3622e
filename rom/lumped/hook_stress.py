"""The hook's stress from the lumped hook's loads and motion: the full-order hook's beams (their
sections and the full-order stress law, fullorder/elements/beam.py `_stress`) loaded quasi-statically
by the cables' pull on the throat, the deck's force on the point, the weight and the inertia of the
full-order hook's nodes as the rigid hook swings (d'Alembert). No fitted parameter.

Beyond the yoke's lateral hinge the shank and point are a chain: each section carries what acts
beyond it. The Y-frame (two legs from the pivot lugs to the yoke) is redundant: its end forces are
the linear static response of the full-order beams (stiffness J^T K_l J of the beam law at the
deployed hook) to the yoke's load and the legs' nodes' loads, the lugs held as the full-order
revolute joints hold them (penalty springs: their give, 0.8 mm at 800 kN, is about the legs' own
stretch, and sets how the legs share a lateral load). Their rotation about the pivot axis carries
the hold-down's moment: the loads above leave that moment unbalanced when the hook's pitch
acceleration is the lumped hook's, and a soft spring at each lug takes it, half each, as the two
equal hold-down dampers of the full-order hook.
During the hook's upswing after a catch that moment (the damper's, at 5-10 rad/s) bends the legs at
the lugs: the full-order hook's stress peaks there then (paper 3.3: the Y-frame's high-stress area
during the upward swing).

Components are taken in the hook's basis (h along it, pivot to point; n the lateral hinge's axis,
normal to it in the body's x-z plane; body y), which is right-handed in that order.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fullorder.elements.beam import _global_force, _local_force, max_stress_Pa
from fullorder.model import BeamSet, beam_subset

N_YOKE_LOADS = 6  # the yoke's force and moment, hook basis
N_STRESS_INPUTS = 15  # hook_stress_Pa's inputs: the swings (6), the pull, the deck's force, gravity (3 each)
# The lugs' soft spring about the pivot axis (any small value: it only takes the hold-down's moment).
LUG_SPRING_N_M_RAD = 1.0e3


class HookStress(NamedTuple):
    """Frozen: the full-order hook's beams (the Y-frame's first) and its nodes' places and masses."""
    beams: BeamSet              # the hook's beams: the Y-frame's n_y, then the shank's and the point's chain
    n_y: int                    # Y-frame beams
    y_influence: np.ndarray     # (n_y, 7, n_loads) their local end forces per unit load (hook basis, deployed)
    leg_along_m: np.ndarray     # (n_leg,) the legs' free nodes: distance along the hook from the pivot
    leg_mass_kg: np.ndarray     # (n_leg,)
    yoke_m: float               # pivot to the yoke (the lateral hinge)
    yoke_mass_kg: float         # the yoke's
    chain_m: np.ndarray         # (n_chain,) the chain's nodes beyond the hinge [m], from its root to the point
    chain_mass_kg: np.ndarray   # (n_chain,)
    throat_node: int            # the chain's node at the throat
    point_node: int


class HookStressWork(NamedTuple):
    """Mutable, preallocated."""
    loads: np.ndarray           # (n_loads,) the Y-frame's: the yoke's force and moment, then the legs' nodes' forces
    nodal: np.ndarray           # (n_chain, 3) the chain's nodes' loads, hook basis
    end_forces: np.ndarray      # (n_beams, 7) the beams' local end forces [N, N m] (full-order beam law's layout)


def _basis(theta: float) -> np.ndarray:
    """(3, 3) columns h, n, y (body frame) of the hook at angle theta below the body's aft axis."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[-c, s, 0.0], [0.0, 0.0, 1.0], [s, c, 0.0]])


def hook_stress_model(built, hook_parts, pivot_b: np.ndarray, deployed_rad: float, joint_N_m: float) -> HookStress:
    """From the full-order hook alone (fullorder.arrest build_model with parts=("hook",), the airframe
    at the origin with the body's attitude: model frame = body frame), its HookParts and its joints'
    penalty stiffness [N/m, and N m/rad about the axes the lugs' revolutes hold] (hook.toml)."""
    fe = built.model
    bm = fe.beams
    order = np.asarray(hook_parts.beams, np.int64)
    parts = list(hook_parts.beam_parts)
    n_y = parts.count("y_frame")
    if parts[:n_y] != ["y_frame"] * n_y:
        raise ValueError("hook stress: the hook's Y-frame beams must come first")
    beams = beam_subset(bm, order)
    basis = _basis(deployed_rad)
    lugs, yoke = set(hook_parts.lugs), hook_parts.yoke
    y_nodes = sorted({int(n) for n in beams.nodes[:n_y].ravel()} - lugs)
    legs = [n for n in y_nodes if n != yoke]
    # The Y-frame's dofs: 6 a node; the lugs held by the full-order joints' penalty springs, their
    # rotation about body y (dof 4) by the soft spring.
    index = {(n, c): 6 * k + c for k, n in enumerate(y_nodes + sorted(lugs)) for c in range(6)}
    size = len(index)
    stiffness = np.zeros((size, size))
    for n in lugs:
        for c in range(6):
            stiffness[index[(n, c)], index[(n, c)]] += LUG_SPRING_N_M_RAD if c == 4 else joint_N_m
    k_local = np.zeros((7, 7))
    unit, out = np.zeros(7), np.zeros(7)
    jacobians = []
    w, vec, q, force, jac = np.zeros((12, 3, 3)), np.zeros(40), np.zeros(12), np.zeros(12), np.zeros((7, 12))
    eye = np.eye(3)
    for k in range(n_y):
        for col in range(7):
            unit[:] = 0.0
            unit[col] = 1.0
            _local_force(beams, k, unit, out)
            k_local[:, col] = out
        i, j = beams.nodes[k]
        q[:] = 0.0
        q[0:3], q[6:9] = fe.x0[i], fe.x0[j]
        _global_force(beams, k, q, eye, eye, w, vec, force, jac)
        ke = jac.T @ k_local @ jac
        dofs = [index.get((int(nd), c), -1) for nd in (i, j) for c in range(6)]
        for a, da in enumerate(dofs):
            for b, db in enumerate(dofs):
                if da >= 0 and db >= 0:
                    stiffness[da, db] += ke[a, b]
        jacobians.append((k_local @ jac, dofs))
    # Unit loads: the yoke's force and moment, then each leg node's force, along h, n, y.
    n_loads = N_YOKE_LOADS + 3 * len(legs)
    rhs = np.zeros((size, n_loads))
    for c in range(3):
        for r in range(3):
            rhs[index[(yoke, r)], c] = basis[r, c]
            rhs[index[(yoke, 3 + r)], 3 + c] = basis[r, c]
        for m, n in enumerate(legs):
            for r in range(3):
                rhs[index[(n, r)], N_YOKE_LOADS + 3 * m + c] = basis[r, c]
    u = np.linalg.solve(stiffness, rhs)
    influence = np.zeros((n_y, 7, n_loads))
    for k, (kj, dofs) in enumerate(jacobians):
        ue = np.array([[u[d, l] if d >= 0 else 0.0 for l in range(n_loads)] for d in dofs])
        influence[k] = kj @ ue
    h = basis[:, 0]
    mass = lambda n: float(fe.mass[fe.dof[n][0]])  # noqa: E731
    along = lambda n: float((fe.x0[n] - pivot_b) @ h)  # noqa: E731
    chain_nodes = [int(beams.nodes[n_y, 0])] + [int(beams.nodes[k, 1]) for k in range(n_y, beams.length.size)]
    yoke_m = along(yoke)
    return HookStress(beams, n_y, influence, np.array([along(n) for n in legs]), np.array([mass(n) for n in legs]),
                      yoke_m, mass(yoke), np.array([along(n) - yoke_m for n in chain_nodes]),
                      np.array([mass(n) for n in chain_nodes]), chain_nodes.index(hook_parts.throat),
                      chain_nodes.index(hook_parts.point))


def new_hook_stress_work(ms: HookStress) -> HookStressWork:
    return HookStressWork(np.zeros(ms.y_influence.shape[2]), np.zeros((ms.chain_m.size, 3)),
                          np.zeros((ms.beams.length.size, 7)))


@njit(cache=True, inline="always")
def hook_stress_Pa(ms, wk, inputs):
    """The largest von Mises stress [Pa] at the hook's beams' ends (hook_end_forces, into
    wk.end_forces, under the full-order stress law)."""
    hook_end_forces(ms, wk, inputs)
    return max_stress_Pa(ms.beams, wk.end_forces)


@njit(cache=True, inline="always")
def hook_end_forces(ms, wk, inputs):
    """The hook's beams' local end forces [N, N m] into wk.end_forces (ms.beams' order). inputs
    (N_STRESS_INPUTS,): the hook's angle theta [rad], its rate [rad/s] and acceleration [rad/s^2]
    (relative to the airframe); the shank's swing psi, its rate and acceleration; the cables' pull
    on the throat [N], the deck's force on the point [N] and gravity [m/s^2], each (3,) in the body
    frame."""
    theta, rate, accel, psi, psi_rate, psi_accel = inputs[0], inputs[1], inputs[2], inputs[3], inputs[4], inputs[5]
    px, py, pz, dx, dy, dz = inputs[6], inputs[7], inputs[8], inputs[9], inputs[10], inputs[11]
    gx, gy, gz = inputs[12], inputs[13], inputs[14]
    c, s = math.cos(theta), math.sin(theta)
    # Hook basis components (h, n, y) of the body-frame vectors.
    ph, pn = -c * px + s * pz, s * px + c * pz
    dh, dn = -c * dx + s * dz, s * dx + c * dz
    gh, gn = -c * gx + s * gz, s * gx + c * gz
    w2 = rate * rate
    cp, sp = math.cos(psi), math.sin(psi)
    nodal = wk.nodal
    # The chain's nodes: external loads, weight and d'Alembert inertia, hook basis.
    for i in range(ms.chain_m.size):
        a, m = ms.chain_m[i], ms.chain_mass_kg[i]
        along = ms.yoke_m + a * cp
        along_rate = -a * sp * psi_rate
        acc_h = -a * (cp * psi_rate * psi_rate + sp * psi_accel) - along * w2
        acc_n = along * accel + 2.0 * along_rate * rate
        acc_y = a * (cp * psi_accel - sp * psi_rate * psi_rate)
        nodal[i, 0] = m * (gh - acc_h)
        nodal[i, 1] = m * (gn - acc_n)
        nodal[i, 2] = m * (gy - acc_y)
    t, p = ms.throat_node, ms.point_node
    nodal[t, 0] += ph
    nodal[t, 1] += pn
    nodal[t, 2] += py
    nodal[p, 0] += dh
    nodal[p, 1] += dn
    nodal[p, 2] += dy
    # The chain, from the point back to its root: each section carries what acts beyond it.
    # e1 along the swung shank, e2 = n, e3 = e1 x e2 (hook basis h, n, y).
    e1h, e1y, e3h, e3y = cp, sp, -sp, cp
    ends = wk.end_forces
    fh = fn = fy = 0.0  # the force beyond the section
    mh = mn = my = 0.0  # its moment about the section
    last = ms.chain_m.size - 1
    for i in range(last, 0, -1):
        # The force beyond node i's section on the near side (node i's load added; its moment about
        # node i unchanged).
        fh += nodal[i, 0]
        fn += nodal[i, 1]
        fy += nodal[i, 2]
        # Element i-1 (node i-1 to node i): end j (node i) moments, then end i (node i-1).
        fl = ends[ms.n_y + i - 1]
        fl[5] = mn
        fl[6] = mh * e3h + my * e3y
        arm = ms.chain_m[i] - ms.chain_m[i - 1]
        # The moment about node i-1: plus (arm e1) x F (e1 has no n component).
        rh, ry = arm * e1h, arm * e1y
        mh -= ry * fn
        mn += ry * fh - rh * fy
        my += rh * fn
        fl[0] = fh * e1h + fy * e1y
        fl[2] = mn
        fl[3] = mh * e3h + my * e3y
        fl[4] = mh * e1h + my * e1y
        fl[1] = -fl[4]
    # The root's own load; then the yoke's: the chain's force and moment about the hinge, and its weight
    # and inertia.
    fh += nodal[0, 0] + ms.yoke_mass_kg * (gh + ms.yoke_m * w2)
    fn += nodal[0, 1] + ms.yoke_mass_kg * (gn - ms.yoke_m * accel)
    fy += nodal[0, 2] + ms.yoke_mass_kg * gy
    loads = wk.loads
    loads[0], loads[1], loads[2], loads[3], loads[4], loads[5] = fh, fn, fy, mh, mn, my
    for k in range(ms.leg_along_m.size):
        l, m = ms.leg_along_m[k], ms.leg_mass_kg[k]
        loads[6 + 3 * k] = m * (gh + l * w2)
        loads[7 + 3 * k] = m * (gn - l * accel)
        loads[8 + 3 * k] = m * gy
    g = ms.y_influence
    for k in range(ms.n_y):
        for r in range(7):
            v = 0.0
            for j in range(loads.size):
                v += g[k, r, j] * loads[j]
            ends[k, r] = v


@njit(cache=True)
def hook_end_forces_history(ms, wk, inputs, out):
    """hook_end_forces of each row of inputs (n, N_STRESS_INPUTS) into out (n, n_beams, 7) [N, N m]."""
    for i in range(inputs.shape[0]):
        hook_end_forces(ms, wk, inputs[i])
        out[i] = wk.end_forces
