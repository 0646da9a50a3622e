"""The three landing gears as the full-order model has them, stepped on their own: each gear's
unsprung axle (3 dofs) and wheel spin (1 dof) under the full-order strut and tire laws
(fullorder/elements/strut.py, tire.py: the same compiled kernels, called on a gears-only model),
with the airframe's motion over the frame given. No fitted parameter.

The gears-only model is built once per configuration at the identity pose, so its body-frame data
stay in the body frame: the airframe's attitude R (body -> frame) is the body's rotation. Over a
frame the airframe moves at its frame-start velocity and angular velocity; the axles and spins
step by symplectic Euler, explicit in the strut's and the tire's normal forces and linearly
implicit in the tire's slip friction (_velocity_update). The substep is the frame itself
(SUBSTEP_S) unless the gears' stiffest linear spring needs less (stable_substep_s: the nose strut's
lateral spring on its axle, 1.23 ms for the shipped gears; 1.2 ms ran stable on the held-out
landings' full-order airframe paths, 1.3 ms blew up). On those paths at 1 ms the peak tire loads
are the full-order ones to 0.6 %, the spin-up forces to 3 %. The wrench each gear puts on the
airframe (force [N], moment about the CG [N m], frame) and its loads are means over the frame.

Frame: the landing-area frame (z down, deck at z = 0, the deck plane at rest in it).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fullorder.elements.strut import strut_force
from fullorder.elements.tire import friction_slope, tire_force
from fullorder.linalg import dense_lu_solve

from ..features import GEAR_DIAGNOSTICS

SUBSTEP_S = 1.0e-3  # s, the longest substep
STABILITY_MARGIN = 0.85  # the substep at most this fraction of stable_substep_s
N_GEAR = 3
# LumpedGearState.load columns: rom.features GEAR_DIAGNOSTICS (tire normal, longitudinal, lateral
# force [N], stroke [m], strut axial force [N]), then the strut's gas and oil force [N].
LOADS = (*GEAR_DIAGNOSTICS, "gas_N", "oil_N")


class LumpedLandingGears(NamedTuple):
    """Frozen: the gears (fullorder.arrest GEAR_NAMES order)."""
    struts: object             # the full-order element groups (FEModel.struts, .tires) of a gears-only
    tires: object              # model built at the identity pose
    axle_b: np.ndarray         # (3, 3) axle with the strut extended [m, body frame from the CG]
    axle_kg: np.ndarray        # (3,)
    spin_kg: np.ndarray        # (3,) wheel inertia over radius squared
    gravity_mps2: float
    substep_s: float


class LumpedGearState(NamedTuple):
    """Mutable, preallocated."""
    axle: np.ndarray       # (3, 6) axle position [m], velocity [m/s], frame; nan before the first frame
    spin: np.ndarray       # (3,) tread speed [m/s]
    wrench: np.ndarray     # (3, 6) on the airframe, frame: force [N], moment about the CG [N m]; frame mean
    load: np.ndarray       # (3, len(LOADS)) frame mean
    work: np.ndarray       # (8, 9): strut pos, vel, out; tire pos, vel, out; plane; body offsets
    rot: np.ndarray        # (3, 3, 3): body rotation now, its increment, their product
    diag: np.ndarray       # (2, 6): strut, tire diagnostics of the last substep
    solve: np.ndarray      # (5, 4): a substep's velocity update (_velocity_update): its system, then dq


def stable_substep_s(landing_gear: dict) -> float:
    """The longest stable symplectic Euler step [s] of the gears' linear axle springs (the strut's
    lateral and end-stop springs, the tire's stiffest segment, each on its gear's unsprung mass with
    its own damping): 2 (sqrt(1 + zeta^2) - zeta) / omega, the least over them."""
    strut = landing_gear["strut"]
    limits = []
    for gear in (landing_gear["nose"], landing_gear["main"]):
        m = gear["unsprung_mass_kg"]
        tire_k = np.max(np.diff(gear["tire_force_N"]) / np.diff(gear["tire_deflection_m"]))
        for k, c in ((strut["lateral_stiffness_N_m"], strut["lateral_damping_N_s_m"]),
                     (strut["stop_stiffness_N_m"], 0.0), (tire_k, gear["tire_damping_N_s_m"])):
            omega = math.sqrt(k / m)
            zeta = c / (2.0 * m * omega)
            limits.append(2.0 * (math.sqrt(1.0 + zeta * zeta) - zeta) / omega)
    return min(limits)


def lumped_landing_gears(setup, substep_s: float | None = None) -> LumpedLandingGears:
    """The gears of an arrest setup (fullorder.arrest.ArrestSetup), stepped at substep_s [s] (None:
    SUBSTEP_S split as the gears' stability needs, STABILITY_MARGIN of stable_substep_s at most)."""
    from fullorder.arrest import GEAR_NAMES, BodyState, build_model

    pose = BodyState(np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3))
    built = build_model(setup, pose, -1, 0.0, True, parts=GEAR_NAMES)
    fe = built.model
    axle = np.array([fe.x0[built.gears[g].axle] for g in GEAR_NAMES], float)
    lg = setup.landing_gear
    tables = [lg["nose" if g == "nose" else "main"] for g in GEAR_NAMES]
    if substep_s is None:
        substep_s = SUBSTEP_S / math.ceil(SUBSTEP_S / (STABILITY_MARGIN * stable_substep_s(lg)))
    return LumpedLandingGears(fe.struts, fe.tires, axle, np.array([t["unsprung_mass_kg"] for t in tables], float),
                              np.array([t["wheel_inertia_kg_m2"] / t["tire_radius_m"] ** 2 for t in tables], float),
                              float(fe.gravity[2]), float(substep_s))


def new_gear_state() -> LumpedGearState:
    work = np.zeros((8, 9))
    work[6, 5] = -1.0  # the deck plane: through the origin, normal up (-z), at rest
    return LumpedGearState(np.full((N_GEAR, 6), np.nan), np.zeros(N_GEAR), np.zeros((N_GEAR, 6)),
                           np.zeros((N_GEAR, len(LOADS))), work, np.zeros((3, 3, 3)), np.zeros((2, 6)),
                           np.zeros((5, 4)))


@njit(cache=True, error_model="numpy")
def _start(axle_b, axle, spin, x, r):
    """The axles (st.axle) where the extended struts hold them (axle_b: LumpedLandingGears.axle_b),
    moving with the airframe; wheels not spinning (st.spin)."""
    wx = r[0, 0] * x[10] + r[0, 1] * x[11] + r[0, 2] * x[12]
    wy = r[1, 0] * x[10] + r[1, 1] * x[11] + r[1, 2] * x[12]
    wz = r[2, 0] * x[10] + r[2, 1] * x[11] + r[2, 2] * x[12]
    for g in range(N_GEAR):
        a = axle_b[g]
        d0 = r[0, 0] * a[0] + r[0, 1] * a[1] + r[0, 2] * a[2]
        d1 = r[1, 0] * a[0] + r[1, 1] * a[1] + r[1, 2] * a[2]
        d2 = r[2, 0] * a[0] + r[2, 1] * a[1] + r[2, 2] * a[2]
        axle[g, 0], axle[g, 1], axle[g, 2] = x[0] + d0, x[1] + d1, x[2] + d2
        axle[g, 3] = x[3] + wy * d2 - wz * d1
        axle[g, 4] = x[4] + wz * d0 - wx * d2
        axle[g, 5] = x[5] + wx * d1 - wy * d0
        spin[g] = 0.0


@njit(cache=True, inline="always")
def _velocity_update(axle_kg, spin_kg, gravity_mps2, g, tires, plane, so, to, tire_diag, h, a, rhs):
    """Gear g's change of axle velocity and tread speed over a substep h [s] into rhs (4,) (a: (4, 4)
    scratch for its system): explicit in the strut's and the tire's normal force, linearly implicit
    in the tire's slip friction, (M + h dF/dq) dq = h F for q = (axle velocity (3), tread speed).
    Explicit, the friction's slope (mu F_n / v_s: 180 kN s/m at a 600 kN nose load) over the wheel's
    13 kg made the slip chatter at 0.25 ms substeps (on the held-out landings' full-order airframe
    paths the nose tire's peak longitudinal force, a frame's mean, was 1.7 to 14 times the full-order
    one)."""
    slope, u0, u1, u2, t0, t1, t2 = friction_slope(tires, g, plane, to, tire_diag)
    ha = h * slope
    u = (u0, u1, u2)
    t = (t0, t1, t2)
    n = (plane[3], plane[4], plane[5])
    ut = u0 * t0 + u1 * t1 + u2 * t2
    for i in range(3):  # the slip w = P v - s t: dF/dq = -slope (B^T B - c c^T), B = [P, -t], c = (u, -u.t)
        for j in range(3):
            a[i, j] = ha * ((1.0 if i == j else 0.0) - n[i] * n[j] - u[i] * u[j])
        a[i, i] += axle_kg
        a[i, 3] = a[3, i] = ha * (u[i] * ut - t[i])
        rhs[i] = h * (so[6 + i] + to[i])
    rhs[2] += h * axle_kg * gravity_mps2
    a[3, 3] = spin_kg + ha * (1.0 - ut * ut)
    rhs[3] = h * to[3]
    dense_lu_solve(a, rhs)  # symmetric positive definite (the masses): no pivot collapses


@njit(cache=True, inline="always")
def lumped_gears_step(m, st, x, r, dt):
    """Advance the gears by dt [s] under the airframe state x (13, rom/features layout) with
    attitude r (body -> frame): st.wrench and st.load are the means over the step."""
    # Every array taken out once, before the loops: a NamedTuple's field read in a loop, or a
    # NamedTuple passed on, counts a reference per array in it each time.
    axle, spin, wrench, load, work, rot, diag, solve = st.axle, st.spin, st.wrench, st.load, st.work, st.rot, \
        st.diag, st.solve
    struts, tires, axle_kg, spin_kg, gravity_mps2 = m.struts, m.tires, m.axle_kg, m.spin_kg, m.gravity_mps2
    axle_b, substep_s = m.axle_b, m.substep_s
    if np.isnan(axle[0, 0]):
        _start(axle_b, axle, spin, x, r)
    sp, sv, so = work[0], work[1], work[2]
    tp, tv, to, plane = work[3], work[4], work[5], work[6]
    qn, w, q = rot[0], rot[1], rot[2]
    sd, td = diag[0], diag[1]
    a, dq = solve[:4], solve[4]
    for i in range(3):
        for j in range(3):
            qn[i, j] = r[i, j]
    wx = r[0, 0] * x[10] + r[0, 1] * x[11] + r[0, 2] * x[12]  # angular velocity, frame
    wy = r[1, 0] * x[10] + r[1, 1] * x[11] + r[1, 2] * x[12]
    wz = r[2, 0] * x[10] + r[2, 1] * x[11] + r[2, 2] * x[12]
    n = max(1, int(round(dt / substep_s)))
    h = dt / n
    wrench[:] = 0.0
    load[:] = 0.0
    for i in range(n):
        tau = i * h  # the airframe moved on from the frame start
        for c in range(3):
            sv[c] = x[3 + c]
        sv[3], sv[4], sv[5] = wx, wy, wz
        sp[0], sp[1], sp[2] = x[0] + x[3] * tau, x[1] + x[4] * tau, x[2] + x[5] * tau
        sp[3], sp[4], sp[5] = wx * tau, wy * tau, wz * tau
        for g in range(N_GEAR):
            for c in range(3):
                sp[6 + c] = axle[g, c]
                sv[6 + c] = axle[g, 3 + c]
                tp[c] = axle[g, c]
                tv[c] = axle[g, 3 + c]
            tv[3] = spin[g]
            strut_force(struts, g, sp, sv, qn, w, q, so, sd)
            tire_force(tires, g, plane, tp, tv, to, td)
            # The body's force and moment act about the strut top's body node, the CG.
            for c in range(6):
                wrench[g, c] += so[c] / n
            load[g, 0] += td[0] / n
            load[g, 1] += td[1] / n
            load[g, 2] += td[2] / n
            load[g, 3] += sd[0] / n
            load[g, 4] += sd[2] / n
            load[g, 5] += sd[3] / n
            load[g, 6] += sd[4] / n
            _velocity_update(axle_kg[g], spin_kg[g], gravity_mps2, g, tires, plane, so, to, td, h, a, dq)
            for c in range(3):
                axle[g, 3 + c] += dq[c]
                axle[g, c] += h * axle[g, 3 + c]
            spin[g] += dq[3]


@njit(cache=True, error_model="numpy")
def lumped_gears_run(m, st, xs, rs, dt, wrenches, loads):
    """lumped_gears_step over a recorded airframe path: xs (n, 13), rs (n, 3, 3), frames of dt [s]
    -> wrenches (n, 3, 6), loads (n, 3, len(LOADS))."""
    for k in range(xs.shape[0]):
        lumped_gears_step(m, st, xs[k], rs[k], dt)
        wrenches[k] = st.wrench
        loads[k] = st.load
