"""The online half of the POD-ECSW ROM: a Galerkin-projected Newmark-Newton step on the sampled
elements only (the "reduced mesh"), with the full-order element kernels.

Displacements are u = u_ref + Phi q + u_p with Phi (n_dof, r) M-orthonormal and zero on the fixed and
prescribed dofs, and u_p the prescribed dofs' displacements (the interface, kept physical: the
caller gives them each step). The reduced balance at the step's end (Newmark; the FOM's
fullorder/integrators/generalized_alpha.py with am = af = 0) is
  R(q1) = M_r qdd1 + sum_e xi_e Phi_e^T f_e(u1, v1) - Phi^T f_ext(t1) = 0,   M_r = Phi^T M Phi,
solved by Newton on the r x r tangent cm M_r + Phi_s^T (K_s + cc C_s) Phi_s. The sampled elements with
their ECSW weights xi form their own small model (fullorder.interface.compact_model): the weights
scale the parameters each element's force is linear in, so one assembly of that model gives the
weighted sum, and the online cost grows with the sampled elements and r, not with the full mesh.
Elements kept whole (weight 1) give the exact force on the prescribed dofs: the interface force.
"""

from __future__ import annotations

from typing import NamedTuple

import math

import numpy as np
from numba import njit

from fullorder.assembly import assemble, table_at
from fullorder.elements.segment_contact import update_captures
from fullorder.integrators.generalized_alpha import LINE_SEARCH_AFTER
from fullorder.interface import SCALED_PARAMETERS, compact_model
from fullorder.linalg import dense_lu_solve
from fullorder.model import FEModel, new_state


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
    dq: np.ndarray             # (r,) scratch: the Newton increment
    tangent: np.ndarray        # (r, r) the reduced tangent, dense
    tangent_work: np.ndarray   # (sample n_dof, r) scratch: sample tangent times Phi_s
    load_row: np.ndarray       # (nl,) scratch
    iterations: np.ndarray     # (1,) int Newton iterations of the last step
    pres_target: np.ndarray    # (np,) m: the prescribed dofs' displacements at the next step's end (caller's)
    pres_target_v: np.ndarray  # (np,) m/s: their velocities there, where the caller knows them (nan: Newmark's, as the FOM's)
    pres_u: np.ndarray         # (np,) m, their displacement, velocity, acceleration (Newmark, as the FOM's)
    pres_v: np.ndarray
    pres_a: np.ndarray
    pres_n: np.ndarray         # (3, np) the same three at the step's start
    interface_force: np.ndarray  # (np,) N: force of the elements on the prescribed dofs, after the step
    saved: np.ndarray          # (3, r) q, qd, qdd at the start of a frame that is being cut into steps
    saved_pres: np.ndarray     # (5, np) pres_u, pres_v, pres_a there, and the frame's targets (displacement, velocity)
    saved_capture: np.ndarray  # (n_groups,) the segment contacts' capture times there
    saved_t: np.ndarray        # (1,) s
    work: object               # FEState of the sampled mesh (its u, v, f_int, matrix, element forces)


def reduced_model(model: FEModel, basis: np.ndarray, elements: dict, u_ref: np.ndarray | None = None,
                  segment_contacts: bool = False) -> ReducedModel:
    """The reduced model of `model` on `basis` (n_dof, r) with the sampled elements of each set,
    elements = {set: (indices, weights)} (a set kept whole: all its indices, weights 1), and the
    node-segment contacts kept whole if asked. Sets beyond fullorder.interface.SCALED_PARAMETERS,
    6-dof nodes and rigid bodies are not reduced yet and are refused."""
    phi = np.ascontiguousarray(basis, float)
    if phi.ndim != 2 or phi.shape[0] != model.n_dof:
        raise ValueError(f"basis must be ({model.n_dof} dofs, r), got {phi.shape}")
    unknown = set(elements) - set(SCALED_PARAMETERS)
    if unknown:
        raise ValueError(f"ECSW weights for {sorted(unknown)}: only {', '.join(SCALED_PARAMETERS)} can be reduced so far")
    if np.any(model.dof[:, 3] >= 0) or model.rigid.nodes.size:
        raise ValueError("the model has 6-dof nodes or rigid bodies: the POD-ECSW step reduces translations only")
    constrained = model.free_index < 0
    if np.any(phi[constrained] != 0.0):
        raise ValueError("the basis must be zero on the fixed and prescribed dofs (they are not reduced)")
    for name, (index, xi) in elements.items():
        if np.shape(index) != np.shape(xi) or np.any(np.asarray(xi, float) <= 0.0):
            raise ValueError(f"ECSW elements and weights for {name} must be arrays of one length with positive weights")
    sample, nodes = compact_model(model, {n: np.asarray(i, np.int64) for n, (i, _) in elements.items()},
                                  {n: np.asarray(w, float) for n, (_, w) in elements.items()}, segment_contacts)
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
        sample_ref=np.ascontiguousarray(u0[rows]))


def full_displacement(rm: ReducedModel, q: np.ndarray) -> np.ndarray:
    """u = u_ref + Phi q (n_dof,), or (steps, n_dof) for a history of q."""
    return rm.u_ref + np.asarray(q) @ rm.basis.T


def new_reduced_state(rm: ReducedModel) -> ReducedState:
    r = rm.basis.shape[1]
    z = lambda: np.zeros(r)  # noqa: E731
    n_p = rm.sample.pres_dofs.size
    p = lambda: np.zeros(n_p)  # noqa: E731
    return ReducedState(np.zeros(1), z(), z(), z(), z(), z(), z(), z(), z(), z(), z(), np.zeros((r, r)),
                        np.zeros((rm.sample.n_dof, r)), np.zeros(rm.load_values.shape[1]), np.zeros(1, np.int64),
                        p(), np.full(n_p, np.nan), p(), p(), p(), np.zeros((3, n_p)), p(), np.zeros((3, r)),
                        np.zeros((5, n_p)),
                        np.zeros(rm.sample.segment_contacts.group_capture.size), np.zeros(1), new_state(rm.sample))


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
    """The sampled mesh's u and v from q and qd, and the prescribed dofs'."""
    w = rs.work
    phi = rm.sample_basis
    for d in range(phi.shape[0]):
        u, v = rm.sample_ref[d], 0.0
        for a in range(phi.shape[1]):
            u += phi[d, a] * rs.q[a]
            v += phi[d, a] * rs.qd[a]
        w.u[d] = u
        w.v[d] = v
    pres = rm.sample.pres_dofs
    for m in range(pres.shape[0]):
        w.u[pres[m]] = rs.pres_u[m]
        w.v[pres[m]] = rs.pres_v[m]


@njit(cache=True)
def _reduced_forces(rm, rs, ck, cc):
    """Generalised internal force into rs.residual_r (as sum_e xi_e Phi_e^T f_e) and, if ck or cc
    is not zero, Phi_s^T (ck K_s + cc C_s) Phi_s into rs.tangent."""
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
    tangent = rs.tangent
    tangent[:] = 0.0
    for d in range(phi.shape[0]):  # tangent = Phi_s^T work, a row of work at a time (contiguous sweeps)
        for a in range(r):
            pa = phi[d, a]
            if pa != 0.0:
                for b in range(r):
                    tangent[a, b] += pa * work[d, b]


@njit(cache=True, inline="always")
def _interface_force(rm, rs):
    pres = rm.sample.pres_dofs
    for m in range(pres.shape[0]):
        rs.interface_force[m] = -rs.work.f_int[pres[m]]


@njit(cache=True)
def initialize_reduced(rm, rs):
    """Consistent start at rs.t (q, qd and the prescribed dofs' pres_u, pres_v as the caller set
    them; pres_a zero): qdd from M_r qdd = f_ext_r - f_int_r."""
    rs.pres_a[:] = 0.0
    _external_r(rm, rs, rs.t[0], rs.f_ext_r)
    _reduced_forces(rm, rs, 0.0, 0.0)
    _interface_force(rm, rs)
    r = rs.q.shape[0]
    for a in range(r):
        rs.qdd_n[a] = rs.f_ext_r[a] - rs.residual_r[a]
    rs.tangent[:] = rm.mass_r
    dense_lu_solve(rs.tangent, rs.qdd_n)
    rs.qdd[:] = rs.qdd_n


@njit(cache=True)
def _residual_r(rm, rs, dt, c0, c1, gamma, ck, cc):
    """qdd, qd from q (Newmark), then the reduced residual into rs.residual_r (and the tangent's
    stiffness and damping part if ck or cc is not zero). Returns (inf norm, force scale)."""
    r = rs.q.shape[0]
    for a in range(r):
        rs.qdd[a] = c0 * (rs.q[a] - rs.q_n[a] - dt * rs.qd_n[a]) - c1 * rs.qdd_n[a]
        rs.qd[a] = rs.qd_n[a] + dt * ((1.0 - gamma) * rs.qdd_n[a] + gamma * rs.qdd[a])
    _reduced_forces(rm, rs, ck, cc)
    rnorm, scale = 0.0, 0.0
    for a in range(r):
        ma = 0.0
        for b in range(r):
            ma += rm.mass_r[a, b] * rs.qdd[b]
        res = ma + rs.residual_r[a] - rs.f_ext_r[a]
        pn = 0.0  # the force that changes the mode's momentum by its whole value in one step (the FOM's floor)
        for b in range(r):
            pn += rm.mass_r[a, b] * rs.qd_n[b]
        scale = max(scale, abs(ma), abs(rs.residual_r[a]), abs(rs.f_ext_r[a]), abs(pn) / dt)
        rs.residual_r[a] = res
        rnorm = max(rnorm, abs(res))
    return rnorm, scale


@njit(cache=True)
def reduced_step(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter):
    """Advance rs by dt with Newmark (beta, gamma), the prescribed dofs to rs.pres_target. Converged
    when the increment's norm (M-norm, kg^0.5 m) is below tol_q and the residual below tol_r times
    the largest generalised force. Returns True on convergence (the state is left at the start of
    the step otherwise)."""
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
    for m in range(rs.pres_u.shape[0]):  # the prescribed dofs' Newmark kinematics, as the FOM's
        rs.pres_n[0, m], rs.pres_n[1, m], rs.pres_n[2, m] = rs.pres_u[m], rs.pres_v[m], rs.pres_a[m]
        rs.pres_u[m] = rs.pres_target[m]
        if math.isnan(rs.pres_target_v[m]):
            rs.pres_a[m] = c0 * (rs.pres_u[m] - rs.pres_n[0, m] - dt * rs.pres_n[1, m]) - c1 * rs.pres_n[2, m]
            rs.pres_v[m] = rs.pres_n[1, m] + dt * ((1.0 - gamma) * rs.pres_n[2, m] + gamma * rs.pres_a[m])
        else:  # the caller's velocity (Newmark's, from a path with kinks, rings about it undamped)
            rs.pres_v[m] = rs.pres_target_v[m]
            rs.pres_a[m] = (rs.pres_v[m] - rs.pres_n[1, m]) / dt
    converged = False
    dq_norm = math.inf
    r0 = 0.0  # residual of the predictor: the floor of the force scale (as the FOM's)
    for it in range(max_iter + 1):
        if dq_norm <= tol_q:  # a force-only evaluation decides convergence (as the FOM's)
            rnorm, scale = _residual_r(rm, rs, dt, c0, c1, gamma, 0.0, 0.0)
            if rnorm <= tol_r * max(scale, r0, 1e-300):
                converged = True
                rs.iterations[0] = it
                break
        if it == max_iter:
            break
        rnorm, scale = _residual_r(rm, rs, dt, c0, c1, gamma, 1.0, cc)
        if it == 0:
            r0 = rnorm
        for a in range(r):
            for b in range(r):
                rs.tangent[a, b] += c0 * rm.mass_r[a, b]
        if not dense_lu_solve(rs.tangent, rs.residual_r):
            break
        s2 = 0.0
        for a in range(r):
            rs.dq[a] = rs.residual_r[a]
            rs.q[a] -= rs.dq[a]
            s2 += rs.dq[a] * rs.dq[a]
        dq_norm = math.sqrt(s2)
        if it >= LINE_SEARCH_AFTER:  # backtrack while the residual grows (contact and friction kinks)
            frac = 1.0
            for _ in range(4):
                if _residual_r(rm, rs, dt, c0, c1, gamma, 0.0, 0.0)[0] < rnorm:
                    break
                for a in range(r):
                    rs.q[a] += 0.5 * frac * rs.dq[a]
                frac *= 0.5
            dq_norm *= frac
    if not converged:
        rs.q[:] = rs.q_n
        rs.qd[:] = rs.qd_n
        rs.qdd[:] = rs.qdd_n
        rs.pres_u[:] = rs.pres_n[0]
        rs.pres_v[:] = rs.pres_n[1]
        rs.pres_a[:] = rs.pres_n[2]
        return False
    _interface_force(rm, rs)
    update_captures(rm.sample, rs.work, t1)
    rs.t[0] = t1
    return True


@njit(cache=True)
def reduced_advance(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter, max_cuts):
    """Advance by dt to rs.pres_target as one step or, where Newton fails (an impact), as 2, 4, ...
    2^max_cuts steps with the target interpolated linearly (the FOM solver's step cuts). Returns True
    on success; the state is left at the start otherwise."""
    rs.saved[0], rs.saved[1], rs.saved[2] = rs.q, rs.qd, rs.qdd
    rs.saved_pres[0], rs.saved_pres[1], rs.saved_pres[2] = rs.pres_u, rs.pres_v, rs.pres_a
    rs.saved_pres[3], rs.saved_pres[4] = rs.pres_target, rs.pres_target_v
    rs.saved_capture[:] = rs.work.segment_capture_t
    rs.saved_t[0] = rs.t[0]
    for cut in range(max_cuts + 1):
        n = 1 << cut
        ok = True
        for i in range(1, n + 1):
            for m in range(rs.pres_target.shape[0]):
                rs.pres_target[m] = rs.saved_pres[0, m] + (rs.saved_pres[3, m] - rs.saved_pres[0, m]) * i / n
                rs.pres_target_v[m] = rs.saved_pres[1, m] + (rs.saved_pres[4, m] - rs.saved_pres[1, m]) * i / n
            if not reduced_step(rm, rs, dt / n, beta, gamma, tol_q, tol_r, max_iter):
                ok = False
                break
        if ok:
            return True
        rs.q[:], rs.qd[:], rs.qdd[:] = rs.saved[0], rs.saved[1], rs.saved[2]
        rs.pres_u[:], rs.pres_v[:], rs.pres_a[:] = rs.saved_pres[0], rs.saved_pres[1], rs.saved_pres[2]
        rs.work.segment_capture_t[:] = rs.saved_capture
        rs.t[0] = rs.saved_t[0]
    rs.pres_target[:], rs.pres_target_v[:] = rs.saved_pres[3], rs.saved_pres[4]
    return False


@njit(cache=True)
def reduced_run(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter, max_cuts, pres_targets, q_history, force_history):
    """Frames of dt, one per row of pres_targets (frames, np: the prescribed dofs at each frame's end);
    q_history[k] = q and force_history[k] = the interface force after frame k + 1. Returns the frames done."""
    for k in range(pres_targets.shape[0]):
        rs.pres_target[:] = pres_targets[k]
        if not reduced_advance(rm, rs, dt, beta, gamma, tol_q, tol_r, max_iter, max_cuts):
            return k
        q_history[k] = rs.q
        force_history[k] = rs.interface_force
    return pres_targets.shape[0]
