"""The online half of the POD-ECSW ROM: a Galerkin-projected Newmark-Newton step on the sampled
elements only (the "reduced mesh"), with the full-order element kernels.

Displacements are u = u_ref + Phi q with Phi (n_dof, r) M-orthonormal. The reduced balance at the
step's end (Newmark; the FOM's fullorder/integrators/generalized_alpha.py with am = af = 0) is
  R(q1) = M_r qdd1 + sum_e xi_e Phi_e^T f_e(u1, v1) - Phi^T f_ext(t1) = 0,   M_r = Phi^T M Phi,
solved by Newton on the r x r tangent cm M_r + Phi_s^T (K_s + cc C_s) Phi_s. The sampled elements with
their ECSW weights xi form their own small model (`sampled_mesh`): the weights scale the elements'
parameters (a bar's force is linear in EA and c), so one assembly of that model gives the weighted
sum, and the online cost grows with the sampled elements and r, not with the full mesh.
"""

from __future__ import annotations

from typing import NamedTuple

import math

import numpy as np
from numba import njit

from fullorder.assembly import assemble, table_at
from fullorder.linalg import band_lu_solve
from fullorder.model import FEModel, ModelBuilder, new_state

WEIGHTED_SETS = ("bars",)  # element sets whose forces scale linearly with the weights applied so far


class ReducedModel(NamedTuple):
    """Frozen POD-ECSW model: basis, reduced mass and loads, and the weighted sampled mesh."""
    basis: np.ndarray          # (n_dof, r) Phi, M-orthonormal, in the full model's dofs
    u_ref: np.ndarray          # (n_dof,) m, reference displacement (u = u_ref + Phi q)
    mass_r: np.ndarray         # (r, r) Phi^T M Phi
    gravity_r: np.ndarray      # (r,) Phi^T (M g): the weight's generalised force
    load_times: np.ndarray     # (nt,) s, the full model's load tables
    load_r: np.ndarray         # (nl, r) Phi rows of the loaded dofs: generalised force per table column
    load_values: np.ndarray    # (nt, nl) N
    sample: FEModel            # the sampled elements, weighted, on the nodes they touch
    sample_basis: np.ndarray   # (sample n_dof, r) Phi rows of the sampled mesh's dofs
    sample_ref: np.ndarray     # (sample n_dof,) u_ref on the sampled mesh
    elements: np.ndarray       # (k,) int sampled bars (indices into the full model's bars)
    weights: np.ndarray        # (k,) ECSW weights


class ReducedState(NamedTuple):
    t: np.ndarray              # (1,) s
    q: np.ndarray              # (r,) generalised displacements
    qd: np.ndarray             # (r,)
    qdd: np.ndarray            # (r,)
    q_n: np.ndarray            # (r,) at the step's start
    qd_n: np.ndarray
    qdd_n: np.ndarray
    f_ext_r: np.ndarray        # (r,) generalised external force at t (loads + weight + user)
    f_user_r: np.ndarray       # (r,) generalised user load for the step being taken
    residual_r: np.ndarray     # (r,) scratch
    tangent: np.ndarray        # (2r - 1, r) dense tangent in band storage (band r - 1)
    tangent_work: np.ndarray   # (sample n_dof, r) scratch: sample tangent times Phi_s
    load_row: np.ndarray       # (nl,) scratch
    iterations: np.ndarray     # (1,) int Newton iterations of the last step
    work: object               # FEState of the sampled mesh (its u, v, f_int, matrix, bar_force)


def sampled_mesh(model: FEModel, elements: np.ndarray, weights: np.ndarray) -> tuple[FEModel, np.ndarray]:
    """The sampled bars, their EA and damping scaled by the ECSW weights, on the nodes they touch
    (no mass, no constraints: the basis carries those). Returns (model, full-model node of each node)."""
    elements = np.asarray(elements, dtype=np.int64)
    weights = np.asarray(weights, float)
    if elements.shape != weights.shape or np.any(weights <= 0.0):
        raise ValueError("ECSW elements and weights must be arrays of one length with positive weights")
    bars = model.bars
    nodes = np.unique(bars.nodes[elements].ravel())
    local = {int(n): k for k, n in enumerate(nodes)}
    b = ModelBuilder()
    for n in nodes:
        b.add_node(model.x0[n], ndof=6 if model.dof[n, 3] >= 0 else 3)
    for e, w in zip(elements, weights):
        i, j = bars.nodes[e]
        b.add_bar(local[int(i)], local[int(j)], ea=w * bars.ea[e], damping=w * bars.damping[e],
                  tension_only=bool(bars.tension_only[e]), rest_length=float(bars.rest_length[e]),
                  damping_onset=float(bars.damping_onset[e]))
    return b.build(), nodes


def reduced_model(model: FEModel, basis: np.ndarray, elements: dict, u_ref: np.ndarray | None = None) -> ReducedModel:
    """The reduced model of `model` on `basis` (n_dof, r), with ECSW samples per element set:
    elements = {"bars": (indices, weights)}. Sets other than WEIGHTED_SETS, prescribed dofs and
    node-segment contacts are not reduced yet and are refused."""
    phi = np.ascontiguousarray(basis, float)
    if phi.ndim != 2 or phi.shape[0] != model.n_dof:
        raise ValueError(f"basis must be ({model.n_dof} dofs, r), got {phi.shape}")
    unknown = set(elements) - set(WEIGHTED_SETS)
    if unknown:
        raise ValueError(f"ECSW weights for {sorted(unknown)}: only {', '.join(WEIGHTED_SETS)} can be reduced so far")
    others = [name for name in ("springs", "contacts", "beams", "joints", "sheave_cables", "struts", "tires",
                                "torsion_springs") if getattr(model, name)[0].shape[0] > 0]
    if others or model.segment_contacts.radius.size or model.pres_dofs.size or model.rigid.nodes.size:
        raise ValueError(f"the model has parts the POD-ECSW step cannot reduce yet: {others or 'prescribed dofs'}")
    index, xi = elements["bars"]
    sample, nodes = sampled_mesh(model, index, xi)
    rows = np.concatenate([model.dof[n][model.dof[n] >= 0] for n in nodes])
    u0 = np.zeros(model.n_dof) if u_ref is None else np.asarray(u_ref, float)
    weight = np.zeros(model.n_dof)
    for node in range(model.x0.shape[0]):
        for c in range(3):
            weight[model.dof[node, c]] = model.mass[model.dof[node, c]] * model.gravity[c]
    return ReducedModel(
        basis=phi, u_ref=u0, mass_r=phi.T @ (model.mass[:, None] * phi), gravity_r=phi.T @ weight,
        load_times=model.load_times, load_r=np.ascontiguousarray(phi[model.load_dofs]),
        load_values=model.load_values, sample=sample, sample_basis=np.ascontiguousarray(phi[rows]),
        sample_ref=np.ascontiguousarray(u0[rows]), elements=np.asarray(index, np.int64),
        weights=np.asarray(xi, float))


def full_displacement(rm: ReducedModel, q: np.ndarray) -> np.ndarray:
    """u = u_ref + Phi q (n_dof,), or (steps, n_dof) for a history of q."""
    return rm.u_ref + np.asarray(q) @ rm.basis.T


def new_reduced_state(rm: ReducedModel) -> ReducedState:
    r = rm.basis.shape[1]
    z = lambda: np.zeros(r)  # noqa: E731
    return ReducedState(np.zeros(1), z(), z(), z(), z(), z(), z(), z(), z(), z(), np.zeros((2 * r - 1, r)),
                        np.zeros((rm.sample.n_dof, r)), np.zeros(rm.load_values.shape[1]), np.zeros(1, np.int64),
                        new_state(rm.sample))


@njit(cache=True, inline="always")
def _external_r(rm, rs, t, out):
    """out = Phi^T f_ext(t): tabulated loads, weight and the user load."""
    for a in range(out.shape[0]):
        out[a] = rm.gravity_r[a] + rs.f_user_r[a]
    nl = rm.load_r.shape[0]
    if nl > 0:
        table_at(rm.load_times, rm.load_values, t, rs.load_row)
        for m in range(nl):
            for a in range(out.shape[0]):
                out[a] += rm.load_r[m, a] * rs.load_row[m]


@njit(cache=True, inline="always")
def _sample_kinematics(rm, rs):
    """The sampled mesh's u and v from q and qd."""
    w = rs.work
    phi = rm.sample_basis
    for d in range(phi.shape[0]):
        u, v = rm.sample_ref[d], 0.0
        for a in range(phi.shape[1]):
            u += phi[d, a] * rs.q[a]
            v += phi[d, a] * rs.qd[a]
        w.u[d] = u
        w.v[d] = v


@njit(cache=True)
def _reduced_forces(rm, rs, ck, cc):
    """Generalised internal force into rs.residual_r (as sum_e xi_e Phi_e^T f_e) and, if ck or cc
    is not zero, Phi_s^T (ck K_s + cc C_s) Phi_s into rs.tangent (band storage, band r - 1)."""
    w = rs.work
    _sample_kinematics(rm, rs)
    with_matrix = ck != 0.0 or cc != 0.0
    if with_matrix:
        w.matrix[:] = 0.0
    assemble(rm.sample, w, w.u, w.v, w.f_int, w.matrix, ck, cc)
    phi = rm.sample_basis
    r = phi.shape[1]
    for a in range(r):
        s = 0.0
        for d in range(phi.shape[0]):
            s += phi[d, a] * w.f_int[d]
        rs.residual_r[a] = s
    if not with_matrix:
        return
    band = rm.sample.band
    free = rm.sample.free
    nf = free.shape[0]
    work = rs.tangent_work
    work[:] = 0.0
    for j in range(nf):  # work = A Phi_s (rows in the sample's dof numbering)
        for i in range(max(0, j - band), min(nf, j + band + 1)):
            aij = w.matrix[band + i - j, j]
            if aij != 0.0:
                for b in range(r):
                    work[free[i], b] += aij * phi[free[j], b]
    for a in range(r):
        for b in range(r):
            s = 0.0
            for d in range(phi.shape[0]):
                s += phi[d, a] * work[d, b]
            rs.tangent[r - 1 + a - b, b] = s


@njit(cache=True)
def initialize_reduced(rm, rs):
    """Consistent start at rs.t: qdd from M_r qdd = f_ext_r - f_int_r."""
    _external_r(rm, rs, rs.t[0], rs.f_ext_r)
    _reduced_forces(rm, rs, 0.0, 0.0)
    r = rs.q.shape[0]
    for a in range(r):
        rs.qdd_n[a] = rs.f_ext_r[a] - rs.residual_r[a]
    for a in range(r):
        for b in range(r):
            rs.tangent[r - 1 + a - b, b] = rm.mass_r[a, b]
    band_lu_solve(rs.tangent, r - 1, rs.qdd_n)
    rs.qdd[:] = rs.qdd_n


@njit(cache=True)
def reduced_step(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter):
    """Advance rs by dt with Newmark (beta, gamma). Converged when the increment's norm (M-norm,
    kg^0.5 m) is below tol_q and the residual below tol_r times the largest generalised force.
    Returns True on convergence (the state is left at the start of the step otherwise)."""
    r = rs.q.shape[0]
    t1 = rs.t[0] + dt
    rs.q_n[:] = rs.q
    rs.qd_n[:] = rs.qd
    rs.qdd_n[:] = rs.qdd
    _external_r(rm, rs, t1, rs.f_ext_r)
    for a in range(r):
        rs.q[a] = rs.q_n[a] + dt * rs.qd_n[a] + 0.5 * dt * dt * rs.qdd_n[a]
    c0 = 1.0 / (beta * dt * dt)
    c1 = 1.0 / (2.0 * beta) - 1.0
    cc = gamma / (beta * dt)
    converged = False
    dq_norm = math.inf
    for it in range(max_iter + 1):
        for a in range(r):
            rs.qdd[a] = c0 * (rs.q[a] - rs.q_n[a] - dt * rs.qd_n[a]) - c1 * rs.qdd_n[a]
            rs.qd[a] = rs.qd_n[a] + dt * ((1.0 - gamma) * rs.qdd_n[a] + gamma * rs.qdd[a])
        with_matrix = it < max_iter
        _reduced_forces(rm, rs, 1.0 if with_matrix else 0.0, cc if with_matrix else 0.0)
        rnorm, scale = 0.0, 0.0
        for a in range(r):
            ma = 0.0
            for b in range(r):
                ma += rm.mass_r[a, b] * rs.qdd[b]
            res = ma + rs.residual_r[a] - rs.f_ext_r[a]
            scale = max(scale, abs(ma), abs(rs.residual_r[a]), abs(rs.f_ext_r[a]))
            rs.residual_r[a] = res
            rnorm = max(rnorm, abs(res))
        if dq_norm <= tol_q and rnorm <= tol_r * max(scale, 1e-300):
            converged = True
            rs.iterations[0] = it
            break
        if not with_matrix:
            break
        for a in range(r):
            for b in range(r):
                rs.tangent[r - 1 + a - b, b] += c0 * rm.mass_r[a, b]
        if not band_lu_solve(rs.tangent, r - 1, rs.residual_r):
            break
        s2 = 0.0
        for a in range(r):
            rs.q[a] -= rs.residual_r[a]
            s2 += rs.residual_r[a] * rs.residual_r[a]
        dq_norm = math.sqrt(s2)
    if not converged:
        rs.q[:] = rs.q_n
        rs.qd[:] = rs.qd_n
        rs.qdd[:] = rs.qdd_n
        return False
    rs.t[0] = t1
    return True


@njit(cache=True)
def reduced_run(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter, n_steps, q_history):
    """n_steps reduced steps; q_history[k] = q after step k + 1. Returns the steps done."""
    for k in range(n_steps):
        if not reduced_step(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter):
            return k
        q_history[k] = rs.q
    return n_steps
