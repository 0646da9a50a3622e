"""Implicit time stepping of M a + f_int(u, v) = f_ext(t): Newmark-beta, HHT-alpha and generalized-alpha
(Chung & Hulbert 1993, parameterised by the spectral radius at infinity rho_inf), with Newton-Raphson on
the consistent tangent and a banded direct solve (compiled, allocation-free).

Balance at the generalized midpoint, forces interpolated between the step's ends:
  (1 - am) M a1 + am M a0 + (1 - af)(f_int(u1, v1) - f_ext(t1)) + af (f_int(u0, v0) - f_ext(t0)) = 0
  a1 = (u1 - u0 - dt v0)/(beta dt^2) - (1/(2 beta) - 1) a0,  v1 = v0 + dt((1 - gamma) a0 + gamma a1).
Newmark: am = af = 0. HHT (alpha in [0, 1/3]): am = 0, af = alpha, gamma = 1/2 + alpha,
beta = (1 + alpha)^2/4 (OpenSees' HHT alpha is 1 - alpha here). Generalized-alpha:
am = (2 rho - 1)/(rho + 1), af = rho/(rho + 1), gamma = 1/2 - am + af, beta = (1 - am + af)^2/4.
"""

from __future__ import annotations

from typing import NamedTuple

import math

from numba import njit

from ..assembly import assemble, external_force, table_at
from ..elements.beam import update_rotations
from ..elements.rigid_body import rigid_inertia, rigid_initial_accel
from ..elements.segment_contact import update_captures, update_slides
from ..linalg import band_lu_solve
from ..model import E_DISSIPATED, E_EXTERNAL, E_KINETIC, E_STRAIN

STEP_OK, STEP_NO_CONVERGENCE, STEP_PIVOT = 0, 1, 2
LINE_SEARCH_AFTER = 4  # Newton iterations before backtracking starts (contact and friction kinks)


class Scheme(NamedTuple):
    alpha_m: float
    alpha_f: float
    beta: float
    gamma: float
    inertia: float = 1.0  # 0: static equilibrium f_int(u) = f_ext(t1), no inertia or damping


def static() -> Scheme:
    """Static equilibrium at the step's end time (velocities and accelerations set to zero)."""
    return Scheme(0.0, 0.0, 0.25, 0.5, 0.0)


def newmark(beta: float = 0.25, gamma: float = 0.5) -> Scheme:
    """Newmark-beta; the default is the average-acceleration (trapezoidal) rule."""
    return Scheme(0.0, 0.0, beta, gamma)


def hht(alpha: float) -> Scheme:
    """HHT-alpha with alpha in [0, 1/3] (0: average acceleration)."""
    if not 0.0 <= alpha <= 1.0 / 3.0:
        raise ValueError(f"HHT alpha must be in [0, 1/3], got {alpha}")
    return Scheme(0.0, alpha, 0.25 * (1.0 + alpha) ** 2, 0.5 + alpha)


def generalized_alpha(rho_inf: float) -> Scheme:
    """Generalized-alpha with spectral radius rho_inf in [0, 1] at infinite frequency."""
    if not 0.0 <= rho_inf <= 1.0:
        raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf}")
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    return Scheme(am, af, 0.25 * (1.0 - am + af) ** 2, 0.5 - am + af)


@njit(cache=True, inline="always")
def _kinematics(st, dt, beta, gamma, inertia):
    if inertia == 0.0:
        st.a[:] = 0.0
        st.v[:] = 0.0
        return
    c0 = 1.0 / (beta * dt * dt)
    c1 = 1.0 / (2.0 * beta) - 1.0
    for d in range(st.u.shape[0]):
        st.a[d] = c0 * (st.u[d] - st.u_n[d] - dt * st.v_n[d]) - c1 * st.a_n[d]
        st.v[d] = st.v_n[d] + dt * ((1.0 - gamma) * st.a_n[d] + gamma * st.a[d])


@njit(cache=True, inline="always")
def _residual(model, st, scheme, dt, out):
    """Residual on the free dofs into out (reordered); returns (inf norm, force scale). The scale
    is the largest force term, and at least the force that changes a dof's momentum by its whole
    value in one step (so free flight, with every force zero, still has a scale)."""
    am, af = scheme.alpha_m, scheme.alpha_f
    rnorm, scale = 0.0, 0.0
    for p in range(model.free.shape[0]):
        d = model.free[p]
        ma = model.mass[d] * st.a[d]
        scale = max(scale, model.mass[d] * abs(st.v_n[d]) / dt)
        r = ((1.0 - am) * (ma + st.inertia[d]) + am * (model.mass[d] * st.a_n[d] + st.inertia_n[d])
             + (1.0 - af) * (st.f_int[d] - st.f_ext[d]) + af * (st.f_int_n[d] - st.f_ext_n[d]))
        out[p] = r
        rnorm = max(rnorm, abs(r))
        scale = max(scale, abs(ma), st.inertia_scale[d], abs(st.f_int[d]), abs(st.f_ext[d]))
    return rnorm, scale


@njit(cache=True)
def _forces(model, st, ck, cc, cm_rigid, cg_rigid):
    """Internal forces (and, if the coefficients are not zero, the tangent) at the current iterate,
    including the rigid bodies' inertial moments. Returns (stored energy, dissipated power, plane
    power, rotational kinetic energy)."""
    strain, power, plane_power = assemble(model, st, st.u, st.v, st.f_int, st.matrix, ck, cc)
    st.inertia[:] = 0.0
    rot_ke = rigid_inertia(model, st, st.u, st.v, st.a, st.inertia, st.inertia_scale, st.matrix, cm_rigid, cg_rigid)
    return strain, power, plane_power, rot_ke


@njit(cache=True, inline="always")
def _reaction_power(model, st):
    """Power delivered through the prescribed dofs: their reaction times their velocity."""
    p = 0.0
    for m in range(model.pres_dofs.shape[0]):
        d = model.pres_dofs[m]
        p += (model.mass[d] * st.a[d] + st.inertia[d] + st.f_int[d] - st.f_ext[d]) * st.v[d]
    return p


@njit(cache=True)
def _line_search(model, st, scheme, dt, r_before, du_norm):
    """Backtrack along the Newton step just taken (held in st.rhs) while the residual grows; returns
    the length of the increment kept."""
    frac = 1.0
    for _ in range(4):
        _kinematics(st, dt, scheme.beta, scheme.gamma, scheme.inertia)
        _forces(model, st, 0.0, 0.0, 0.0, 0.0)
        r_now = _residual(model, st, scheme, dt, st.r)[0]
        if r_now < r_before:
            break
        for p in range(model.free.shape[0]):  # step back by half of what is left of the increment
            st.u[model.free[p]] += 0.5 * frac * st.rhs[p]
        frac *= 0.5
    return du_norm * frac


@njit(cache=True)
def step(model, st, scheme, dt, tol_u, tol_r, max_iter):
    """Advance st by dt. Converged when the last Newton increment (2-norm, m or rad) is below tol_u
    and the residual (inf norm) below tol_r times the largest force term (or the predictor's
    residual, if larger). Returns STEP_*; on failure the state is left at the start of the step."""
    beta, gamma = scheme.beta, scheme.gamma
    t1 = st.t[0] + dt
    st.u_n[:] = st.u
    st.v_n[:] = st.v
    st.a_n[:] = st.a
    st.f_int_n[:] = st.f_int
    st.f_ext_n[:] = st.f_ext
    st.inertia_n[:] = st.inertia
    external_force(model, st, t1, st.f_ext)
    for d in range(st.u.shape[0]):  # constant-acceleration predictor (static: the last state)
        st.u[d] = st.u_n[d] + scheme.inertia * (dt * st.v_n[d] + 0.5 * dt * dt * st.a_n[d])
    if model.pres_dofs.shape[0] > 0:
        if st.pres_from_user[0] == 1:
            st.pres_row[:] = st.pres_user
        else:
            table_at(model.pres_times, model.pres_values, t1, st.pres_row)
        for m in range(model.pres_dofs.shape[0]):
            st.u[model.pres_dofs[m]] = st.pres_row[m]
    ck = 1.0 - scheme.alpha_f
    cc = ck * gamma / (beta * dt) * scheme.inertia
    cm = (1.0 - scheme.alpha_m) / (beta * dt * dt) * scheme.inertia
    cg = (1.0 - scheme.alpha_m) * gamma / (beta * dt) * scheme.inertia
    band = model.band
    du_norm = math.inf
    r0 = 0.0  # residual of the predictor: the floor of the force scale
    status = STEP_NO_CONVERGENCE
    strain, power, plane_power, rot_ke = 0.0, 0.0, 0.0, 0.0
    for it in range(max_iter + 1):
        _kinematics(st, dt, beta, gamma, scheme.inertia)
        check_only = du_norm <= tol_u
        if check_only:  # a force-only evaluation decides convergence
            strain, power, plane_power, rot_ke = _forces(model, st, 0.0, 0.0, 0.0, 0.0)
            rnorm, scale = _residual(model, st, scheme, dt, st.rhs)
            if rnorm <= tol_r * max(scale, r0, 1e-300):
                status = STEP_OK
                st.iterations[0] = it
                st.residual[0] = rnorm
                break
        if it == max_iter:
            _forces(model, st, 0.0, 0.0, 0.0, 0.0)
            st.residual[0] = _residual(model, st, scheme, dt, st.rhs)[0]
            break
        st.matrix[:] = 0.0
        strain, power, plane_power, rot_ke = _forces(model, st, ck, cc, cm, cg)
        rnorm, scale = _residual(model, st, scheme, dt, st.rhs)
        if it == 0:
            r0 = rnorm
        for p in range(model.free.shape[0]):
            st.matrix[band, p] += cm * model.mass[model.free[p]]
        if not band_lu_solve(st.matrix, band, st.rhs):
            status = STEP_PIVOT
            break
        s2 = 0.0
        for p in range(model.free.shape[0]):
            st.u[model.free[p]] -= st.rhs[p]
            s2 += st.rhs[p] * st.rhs[p]
        du_norm = math.sqrt(s2)
        if it >= LINE_SEARCH_AFTER:
            du_norm = _line_search(model, st, scheme, dt, rnorm, du_norm)
    if status != STEP_OK:
        st.u[:] = st.u_n
        st.v[:] = st.v_n
        st.a[:] = st.a_n
        st.f_int[:] = st.f_int_n
        st.f_ext[:] = st.f_ext_n
        st.inertia[:] = st.inertia_n
        return status
    # Energies: kinetic and stored at t1; dissipated and external work by the trapezoidal rule.
    kin = rot_ke
    work = 0.0
    for d in range(st.u.shape[0]):
        kin += 0.5 * model.mass[d] * st.v[d] * st.v[d]
        work += 0.5 * (st.f_ext_n[d] + st.f_ext[d]) * (st.u[d] - st.u_n[d])
    reaction = _reaction_power(model, st)
    st.energy[E_KINETIC] = kin
    st.energy[E_STRAIN] = strain
    st.energy[E_DISSIPATED] += 0.5 * (st.power[0] + power) * dt
    st.energy[E_EXTERNAL] += work + 0.5 * (st.power[1] + plane_power + st.power[2] + reaction) * dt
    st.power[0], st.power[1], st.power[2] = power, plane_power, reaction
    update_rotations(model, st)
    update_captures(model, st, t1)
    released = update_slides(model, st)  # the rope through a captured ring: friction's work
    st.energy[E_STRAIN] -= released
    st.energy[E_DISSIPATED] += released
    st.t[0] = t1
    return STEP_OK


@njit(cache=True)
def initialize(model, st):
    """Consistent start at st.t: forces at (u, v), accelerations from M a = f_ext - f_int, energies."""
    st.u_n[:] = st.u  # rotation increments are measured from the start
    external_force(model, st, st.t[0], st.f_ext)
    strain, power, plane_power = assemble(model, st, st.u, st.v, st.f_int, st.matrix, 0.0, 0.0)
    kin = 0.0
    for d in range(st.u.shape[0]):
        m = model.mass[d]
        st.a[d] = (st.f_ext[d] - st.f_int[d]) / m if (m > 0.0 and model.free_index[d] >= 0) else 0.0
        kin += 0.5 * m * st.v[d] * st.v[d]
    rigid_initial_accel(model, st)
    st.inertia[:] = 0.0
    kin += rigid_inertia(model, st, st.u, st.v, st.a, st.inertia, st.inertia_scale, st.matrix, 0.0, 0.0)
    st.energy[E_KINETIC] = kin
    st.energy[E_STRAIN] = strain
    st.power[0], st.power[1], st.power[2] = power, plane_power, _reaction_power(model, st)


@njit(cache=True)
def integrate(model, st, scheme, dt, n_steps, tol_u, tol_r, max_iter, record_dofs, history, energies, iters):
    """Up to n_steps steps of dt; after step k (1-based) history[k] = u[record_dofs], energies[k] =
    st.energy, iters[k] = Newton iterations. Returns (steps done, status of the step that stopped)."""
    for k in range(n_steps):
        status = step(model, st, scheme, dt, tol_u, tol_r, max_iter)
        if status != STEP_OK:
            return k, status
        for m in range(record_dofs.shape[0]):
            history[k + 1, m] = st.u[record_dofs[m]]
        energies[k + 1] = st.energy
        iters[k + 1] = st.iterations[0]
    return n_steps, STEP_OK
