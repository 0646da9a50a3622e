"""The three landing gears as the full-order model has them, stepped on their own: each gear's
unsprung axle (3 dofs) and wheel spin (1 dof) under the full-order strut and tire laws
(fullorder/elements/strut.py, tire.py: the same compiled kernels, called on a gears-only model),
with the airframe's motion over the frame given. No fitted parameter.

The gears-only model is built once per configuration at the identity pose, so its body-frame data
stay in the body frame: the airframe's attitude R (body -> frame) is the body's rotation. Over a
frame the airframe moves at its frame-start velocity and angular velocity; the axles and spins
step by symplectic Euler at SUBSTEP_S (driven by the held-out landings' full-order airframe paths,
the tire peaks are the full-order ones to 0.1 % at every substep from 5e-5 to 5e-4 s). The wrench
each gear puts on the airframe (force [N], moment about the CG [N m], frame) and its loads are
means over the frame.

Frame: the landing-area frame (z down, deck at z = 0, the deck plane at rest in it).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from fullorder.elements.strut import strut_force
from fullorder.elements.tire import tire_force

from ..features import GEAR_DIAGNOSTICS

SUBSTEP_S = 2.5e-4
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


def lumped_landing_gears(setup, substep_s: float = SUBSTEP_S) -> LumpedLandingGears:
    """The gears of an arrest setup (fullorder.arrest.ArrestSetup)."""
    from fullorder.arrest import GEAR_NAMES, BodyState, build_model

    pose = BodyState(np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3))
    built = build_model(setup, pose, -1, 0.0, True, parts=GEAR_NAMES)
    fe = built.model
    axle = np.array([fe.x0[built.gears[g].axle] for g in GEAR_NAMES], float)
    lg = setup.landing_gear
    tables = [lg["nose" if g == "nose" else "main"] for g in GEAR_NAMES]
    return LumpedLandingGears(fe.struts, fe.tires, axle, np.array([t["unsprung_mass_kg"] for t in tables], float),
                              np.array([t["wheel_inertia_kg_m2"] / t["tire_radius_m"] ** 2 for t in tables], float),
                              float(fe.gravity[2]), float(substep_s))


def new_gear_state() -> LumpedGearState:
    work = np.zeros((8, 9))
    work[6, 5] = -1.0  # the deck plane: through the origin, normal up (-z), at rest
    return LumpedGearState(np.full((N_GEAR, 6), np.nan), np.zeros(N_GEAR), np.zeros((N_GEAR, 6)),
                           np.zeros((N_GEAR, len(LOADS))), work, np.zeros((3, 3, 3)), np.zeros((2, 6)))


@njit(cache=True)
def _start(m, st, x, r):
    """The axles where the extended struts hold them, moving with the airframe; wheels not spinning."""
    wx = r[0, 0] * x[10] + r[0, 1] * x[11] + r[0, 2] * x[12]
    wy = r[1, 0] * x[10] + r[1, 1] * x[11] + r[1, 2] * x[12]
    wz = r[2, 0] * x[10] + r[2, 1] * x[11] + r[2, 2] * x[12]
    for g in range(N_GEAR):
        a = m.axle_b[g]
        d0 = r[0, 0] * a[0] + r[0, 1] * a[1] + r[0, 2] * a[2]
        d1 = r[1, 0] * a[0] + r[1, 1] * a[1] + r[1, 2] * a[2]
        d2 = r[2, 0] * a[0] + r[2, 1] * a[1] + r[2, 2] * a[2]
        st.axle[g, 0], st.axle[g, 1], st.axle[g, 2] = x[0] + d0, x[1] + d1, x[2] + d2
        st.axle[g, 3] = x[3] + wy * d2 - wz * d1
        st.axle[g, 4] = x[4] + wz * d0 - wx * d2
        st.axle[g, 5] = x[5] + wx * d1 - wy * d0
        st.spin[g] = 0.0


@njit(cache=True, inline="always")
def lumped_gears_step(m, st, x, r, dt):
    """Advance the gears by dt [s] under the airframe state x (13, rom/features layout) with
    attitude r (body -> frame): st.wrench and st.load are the means over the step."""
    if np.isnan(st.axle[0, 0]):
        _start(m, st, x, r)
    sp, sv, so = st.work[0], st.work[1], st.work[2]
    tp, tv, to, plane = st.work[3], st.work[4], st.work[5], st.work[6]
    qn, w, q = st.rot[0], st.rot[1], st.rot[2]
    struts, tires = m.struts, m.tires  # bound once: each binding counts a reference per array
    for i in range(3):
        for j in range(3):
            qn[i, j] = r[i, j]
    wx = r[0, 0] * x[10] + r[0, 1] * x[11] + r[0, 2] * x[12]  # angular velocity, frame
    wy = r[1, 0] * x[10] + r[1, 1] * x[11] + r[1, 2] * x[12]
    wz = r[2, 0] * x[10] + r[2, 1] * x[11] + r[2, 2] * x[12]
    n = max(1, int(round(dt / m.substep_s)))
    h = dt / n
    st.wrench[:] = 0.0
    st.load[:] = 0.0
    for i in range(n):
        tau = i * h  # the airframe moved on from the frame start
        for c in range(3):
            sv[c] = x[3 + c]
        sv[3], sv[4], sv[5] = wx, wy, wz
        sp[0], sp[1], sp[2] = x[0] + x[3] * tau, x[1] + x[4] * tau, x[2] + x[5] * tau
        sp[3], sp[4], sp[5] = wx * tau, wy * tau, wz * tau
        for g in range(N_GEAR):
            for c in range(3):
                sp[6 + c] = st.axle[g, c]
                sv[6 + c] = st.axle[g, 3 + c]
                tp[c] = st.axle[g, c]
                tv[c] = st.axle[g, 3 + c]
            tv[3] = st.spin[g]
            strut_force(struts, g, sp, sv, qn, w, q, so, st.diag[0])
            tire_force(tires, g, plane, tp, tv, to, st.diag[1])
            # The body's force and moment act about the strut top's body node, the CG.
            for c in range(6):
                st.wrench[g, c] += so[c] / n
            sd, td = st.diag[0], st.diag[1]
            ld = st.load[g]
            ld[0] += td[0] / n
            ld[1] += td[1] / n
            ld[2] += td[2] / n
            ld[3] += sd[0] / n
            ld[4] += sd[2] / n
            ld[5] += sd[3] / n
            ld[6] += sd[4] / n
            for c in range(3):
                acc = (so[6 + c] + to[c]) / m.axle_kg[g]
                if c == 2:
                    acc += m.gravity_mps2
                st.axle[g, 3 + c] += h * acc
                st.axle[g, c] += h * st.axle[g, 3 + c]
            st.spin[g] += h * to[3] / m.spin_kg[g]


@njit(cache=True)
def lumped_gears_run(m, st, xs, rs, dt, wrenches, loads):
    """lumped_gears_step over a recorded airframe path: xs (n, 13), rs (n, 3, 3), frames of dt [s]
    -> wrenches (n, 3, 6), loads (n, 3, len(LOADS))."""
    for k in range(xs.shape[0]):
        lumped_gears_step(m, st, xs[k], rs[k], dt)
        wrenches[k] = st.wrench
        loads[k] = st.load
