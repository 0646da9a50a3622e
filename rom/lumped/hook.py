"""The arresting hook as a rigid bar swinging in pitch about its pivot (the full-order hook,
fullorder/components/hook.py, without its flexibility and lateral swing): the hold-down damper's
moment and its down stop at the deployed angle, the point's penalty contact with the deck (the
full-order contact law), the hook's weight, and the cables' pull on the throat. No fitted parameter.

The hook's angle theta [rad] is measured below the body's aft axis in the body's x-z plane
(rotation about body +y, so theta grows as the hook swings down); a point at distance l along it
sits at pivot_b + l (-cos theta, 0, sin theta). Over a frame the airframe's motion is taken as
rigid at its frame-start state and the cables' pull as that of the last frame; the hook steps by
symplectic Euler at SUBSTEP_S. What it puts on the airframe (frame mean): the pull and the deck's
force through the pivot, the hold-down damper's reaction moment, and the roll and yaw moments of
their lateral part about the pivot, which acts at the yoke, and the centring spring's moment about
the yoke's lateral hinge. Beyond the yoke the shank swings sideways on that hinge (psi, + toward
body +y), a rigid bar of the full-order shank's and point's inertia about the hinge under the pull,
the deck's force on the point, the weight and the centring spring and its stops; under a pull it
lines up with it (soft as the spring is, the swing rings at about 20 Hz under 100 kN and more), and
the swing moves the throat and the point sideways off the body's x-z plane (the full-order throat
by up to 0.34 m at a catch 5.8 m off the centreline). The hook's mass is its own, as the full-order
model splits the aircraft (the airframe carries the rest: hil/scenario/rom_trap.py), so what the
pivot passes on is the forces on the hook and its weight less the rate of its momentum: in its
swings relative to the airframe (_swing_momentum), and as the airframe carries it (over the last
frame; the hook is 0.5 % of the aircraft's mass). Struck up by the deck, the point swings the hook up
and the pivot pushes the airframe down; a hook passing on the deck's force pushed it up. Its stress
(lumped_hook_stress_Pa): the full-order hook's beams under the frame's loads and motion
(hook_stress.py).

Frame: the landing-area frame (z down, deck at z = 0).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .hook_stress import (N_STRESS_INPUTS, HookStress, HookStressWork, hook_stress_Pa, hook_stress_model,
                          new_hook_stress_work)

SUBSTEP_S = 1.0e-4


class LumpedHook(NamedTuple):
    """Frozen."""
    pivot_b: np.ndarray        # (3,) m, body frame from the CG
    throat_m: float            # pivot to throat
    point_m: float             # pivot to point
    yoke_m: float              # pivot to the lateral hinge (the yoke)
    swing_inertia_kg_m2: float  # the shank and point about the hinge
    swing_first_moment_kg_m: float  # their mass times their centre's distance beyond the hinge
    centring_N_m_rad: float    # the hinge's centring spring
    centring_damping_N_m_s: float
    swing_limit_rad: float     # its stops
    swing_stop_N_m_rad: float
    deployed_rad: float        # the down stop
    inertia_kg_m2: float       # about the pivot's pitch axis
    first_moment_kg_m: float   # mass times the distance from the pivot to the hook's centre of mass
    mass_kg: float             # the hook's
    hold_preload_N_m: float
    hold_stiffness_N_m_rad: float
    hold_damping_N_m_s: float
    stop_stiffness_N_m_rad: float
    deck_stiffness_N_m: float
    deck_damping_N_s_m2: float  # Hunt-Crossley: c delta d(delta)/dt
    deck_friction: float
    gravity_mps2: float
    substep_s: float
    stress: HookStress         # the full-order hook's beams, for its stress


class LumpedHookState(NamedTuple):
    """Mutable, preallocated."""
    angle: np.ndarray      # (4,) theta [rad], its rate [rad/s]; psi [rad], the shank's swing about the
                           # yoke's hinge (+ toward body +y), its rate [rad/s]
    throat: np.ndarray     # (6,) the throat's position [m] and velocity [m/s], frame
    point: np.ndarray      # (6,) the point's
    wrench: np.ndarray     # (6,) on the airframe, frame: force [N], moment about the CG [N m]; frame mean
    deck_N: np.ndarray     # (1,) the deck's normal force on the point, frame mean
    stress_inputs: np.ndarray  # (N_STRESS_INPUTS,) the last step's, for hook_stress.py: its swings and
                               # loads (body frame; the deck's force the step's mean)
    stress_work: HookStressWork
    carried: np.ndarray    # (4,) the hook's momentum [kg m/s, frame] as the airframe carries it (swings
                           # aside) at the last frame's start; then 1 once it holds one


def lumped_hook(setup) -> LumpedHook:
    """The hook of an arrest setup (fullorder.arrest.ArrestSetup): geometry from the aircraft's hook
    table, hold-down and contact from hook.toml, mass and inertia from the full-order hook's nodes."""
    from fullorder.arrest import BodyState, build_model

    ah, h = setup.aircraft["hook"], setup.hook
    pose = BodyState(np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3))
    built = build_model(setup, pose, -1, 0.0, True, parts=("hook",))
    fe = built.model
    pivot = np.asarray(ah["pivot_m"], float)
    lo, hi = built.node_ranges["hook"]
    yoke = float(h["geometry"]["y_frame_length_m"])
    inertia = first = swing_inertia = swing_first = total = 0.0
    for k in range(lo, hi):
        d = fe.dof[k]
        if d[0] < 0:
            continue
        r = fe.x0[k] - pivot
        m = fe.mass[d[0]]
        total += m
        inertia += m * (r[0] ** 2 + r[2] ** 2) + (fe.mass[d[4]] if d[4] >= 0 else 0.0)
        along = math.hypot(r[0], r[2])
        first += m * along
        beyond = along - yoke
        if beyond > 1e-9:
            swing_inertia += m * beyond ** 2
            swing_first += m * beyond
    hd, con, ce = h["hold_down"], h["contact"], h["centring"]
    return LumpedHook(pivot, ah["length_m"] - h["geometry"]["throat_from_point_m"], float(ah["length_m"]), yoke,
                      swing_inertia, swing_first, float(ce["stiffness_N_m_rad"]), float(ce["damping_N_m_s"]),
                      math.radians(ce["limit_deg"]), float(ce["stop_stiffness_N_m_rad"]),
                      math.radians(ah["deployed_angle_deg"]), inertia, first, total, hd["preload_N_m"],
                      hd["stiffness_N_m_rad"], hd["damping_N_m_s"], hd["stop_stiffness_N_m_rad"],
                      con["deck_stiffness_N_m"], con["deck_damping_N_s_m2"], con["deck_friction"],
                      float(fe.gravity[2]), SUBSTEP_S,
                      hook_stress_model(built, built.hook, pivot, math.radians(ah["deployed_angle_deg"]),
                                        float(con["joint_stiffness_N_m"])))


def new_hook_state(m: LumpedHook) -> LumpedHookState:
    return LumpedHookState(np.array([m.deployed_rad, 0.0, 0.0, 0.0]), np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(1),
                           np.zeros(N_STRESS_INPUTS), new_hook_stress_work(m.stress), np.zeros(4))


@njit(cache=True, inline="always")
def _hook_point(m, x, r, theta, rate, cos_psi, sin_psi, psi_rate, length, tau, out):
    """Position and velocity (frame) of the point `length` [m] along the hook at theta, swinging at
    rate [rad/s], the shank beyond the yoke swung by psi (its cosine and sine) at psi_rate [rad/s],
    on the airframe x (13, rom/features layout) with attitude r moved on by tau [s] at its velocity
    -> out (6,)."""
    c, s = math.cos(theta), math.sin(theta)
    arm = max(length - m.yoke_m, 0.0)
    along, lateral = length - arm + arm * cos_psi, arm * sin_psi
    b0, b1, b2 = m.pivot_b[0] - along * c, m.pivot_b[1] + lateral, m.pivot_b[2] + along * s  # body frame
    # Its velocity from the swings, body frame.
    e0, e1, e2 = along * s * rate + lateral * psi_rate * c, arm * cos_psi * psi_rate, \
        along * c * rate - lateral * psi_rate * s
    wx, wy, wz = x[10], x[11], x[12]  # body rates
    v0, v1, v2 = e0 + wy * b2 - wz * b1, e1 + wz * b0 - wx * b2, e2 + wx * b1 - wy * b0
    for i in range(3):
        out[i] = x[i] + tau * x[3 + i] + r[i, 0] * b0 + r[i, 1] * b1 + r[i, 2] * b2
        out[3 + i] = x[3 + i] + r[i, 0] * v0 + r[i, 1] * v1 + r[i, 2] * v2


@njit(cache=True, inline="always")
def _swing_momentum(m, theta, rate, psi, psi_rate):
    """The hook's momentum [kg m/s, body frame] in its pitch swing theta at rate [rad/s] and the shank's
    lateral swing psi at psi_rate [rad/s], relative to the airframe."""
    c, s = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    lateral = m.swing_first_moment_kg_m * psi_rate
    return m.first_moment_kg_m * s * rate + lateral * sp * c, lateral * cp, m.first_moment_kg_m * c * rate - lateral * sp * s


@njit(cache=True, inline="always")
def lumped_hook_step(m, st, x, r, pull, dt):
    """Advance the hook by dt [s] on the airframe x (13) with attitude r (body -> frame) under the
    cables' pull (3,) [N, frame] on the throat: st.wrench, st.deck_N (frame means), st.stress_inputs,
    st.point at the step's end, and st.throat with the step's end angles on the airframe as given
    (what the trap logs; hook_throat places it for the next frame)."""
    # The pull and gravity in the body frame (the pull held over the step).
    px = r[0, 0] * pull[0] + r[1, 0] * pull[1] + r[2, 0] * pull[2]
    py = r[0, 1] * pull[0] + r[1, 1] * pull[1] + r[2, 1] * pull[2]
    pz = r[0, 2] * pull[0] + r[1, 2] * pull[1] + r[2, 2] * pull[2]
    gx, gy, gz = r[2, 0] * m.gravity_mps2, r[2, 1] * m.gravity_mps2, r[2, 2] * m.gravity_mps2
    n = max(1, int(round(dt / m.substep_s)))
    h = dt / n
    w = st.wrench
    for i in range(6):
        w[i] = 0.0
    st.deck_N[0] = 0.0
    th, om, psi, psi_rate = st.angle[0], st.angle[1], st.angle[2], st.angle[3]
    th0, om0 = th, om
    throat_arm, point_arm = m.throat_m - m.yoke_m, m.point_m - m.yoke_m
    cp, sp = math.cos(psi), math.sin(psi)
    c0, s0 = math.cos(th), math.sin(th)
    # The swing, stepped once a frame (it rings at 10-40 Hz): about the hinge, arm (F_y cos psi -
    # F_h sin psi) for a force F at arm beyond it (F_h: along the unswung hook), against the
    # centring spring, its damper and its stops; the deck's share comes from the substeps.
    centring = m.centring_N_m_rad * psi + m.centring_damping_N_m_s * psi_rate
    if abs(psi) > m.swing_limit_rad:
        centring += m.swing_stop_N_m_rad * (psi - math.copysign(m.swing_limit_rad, psi))
    ps = throat_arm * (py * cp - (s0 * pz - c0 * px) * sp) \
        + m.swing_first_moment_kg_m * (gy * cp - (s0 * gz - c0 * gx) * sp) - centring
    pt = st.point
    for k in range(n):
        c, s = math.cos(th), math.sin(th)
        # Pitch: each force's moment about the pivot's axis, at its place along the hook.
        q = (m.yoke_m + throat_arm * cp) * (s * px + c * pz) + m.first_moment_kg_m * (s * gx + c * gz)
        hold = m.hold_preload_N_m + m.hold_stiffness_N_m_rad * (m.deployed_rad - th) - m.hold_damping_N_m_s * om
        if th > m.deployed_rad:
            hold -= m.stop_stiffness_N_m_rad * (th - m.deployed_rad)
        _hook_point(m, x, r, th, om, cp, sp, psi_rate, m.point_m, k * h, pt)
        if pt[2] > 0.0:  # the point in the deck: its normal force (up, -z) and friction against its slide
            nrm = max(0.0, m.deck_stiffness_N_m * pt[2] + m.deck_damping_N_s_m2 * pt[2] * pt[5])
            slide = math.sqrt(pt[3] * pt[3] + pt[4] * pt[4] + 0.05 * 0.05)
            fx, fy, fz = -m.deck_friction * nrm * pt[3] / slide, -m.deck_friction * nrm * pt[4] / slide, -nrm
            fdx = r[0, 0] * fx + r[1, 0] * fy + r[2, 0] * fz  # body frame
            fdy = r[0, 1] * fx + r[1, 1] * fy + r[2, 1] * fz
            fdz = r[0, 2] * fx + r[1, 2] * fy + r[2, 2] * fz
            q += (m.yoke_m + point_arm * cp) * (s * fdx + c * fdz)
            ps += point_arm * (fdy * cp - (s * fdz - c * fdx) * sp) / n
            st.deck_N[0] += nrm / n
            w[0] += fx / n
            w[1] += fy / n
            w[2] += fz / n
        # The hold-down's reaction on the airframe: -hold about body y, in the frame.
        for i in range(3):
            w[3 + i] -= r[i, 1] * hold / n
        om += h * (q + hold) / m.inertia_kg_m2
        th += h * om
    # The centring spring's reaction: -centring about the hinge's axis (s, 0, c) (psi turns about minus it).
    for i in range(3):
        w[3 + i] -= (r[i, 0] * s0 + r[i, 2] * c0) * centring
    # The step's swings and loads for the stress (the deck's mean force: in w so far).
    si = st.stress_inputs
    si[0], si[1], si[2] = 0.5 * (th0 + th), (th - th0) / dt, (om - om0) / dt
    si[3], si[4], si[5] = psi, psi_rate, ps / m.swing_inertia_kg_m2
    si[6], si[7], si[8], si[12], si[13], si[14] = px, py, pz, gx, gy, gz
    for i in range(3):
        si[9 + i] = r[0, i] * w[0] + r[1, i] * w[1] + r[2, i] * w[2]
    p0x, p0y, p0z = _swing_momentum(m, th0, om0, psi, psi_rate)
    psi_rate += dt * ps / m.swing_inertia_kg_m2
    psi += dt * psi_rate
    st.angle[0], st.angle[1], st.angle[2], st.angle[3] = th, om, psi, psi_rate
    # The swings' d'Alembert force on the airframe (frame mean, body frame then frame).
    p1x, p1y, p1z = _swing_momentum(m, th, om, psi, psi_rate)
    dx, dy, dz = (p0x - p1x) / dt, (p0y - p1y) / dt, (p0z - p1z) / dt
    # The hook's weight, and its momentum as the airframe carries it: its rate over the last frame.
    cx, cy, cz = m.mass_kg * m.pivot_b[0] - m.first_moment_kg_m * c0, m.mass_kg * m.pivot_b[1], \
        m.mass_kg * m.pivot_b[2] + m.first_moment_kg_m * s0
    wx, wy, wz = x[10], x[11], x[12]
    ex, ey, ez = wy * cz - wz * cy, wz * cx - wx * cz, wx * cy - wy * cx
    cm = st.carried
    for i in range(3):
        now = m.mass_kg * x[3 + i] + r[i, 0] * ex + r[i, 1] * ey + r[i, 2] * ez
        w[i] += pull[i] + r[i, 0] * dx + r[i, 1] * dy + r[i, 2] * dz - (now - cm[i]) / dt * cm[3]
        cm[i] = now
    cm[3] = 1.0
    w[2] += m.mass_kg * m.gravity_mps2
    # The forces through the pivot: their moment about the CG.
    pb = m.pivot_b
    ax = r[0, 0] * pb[0] + r[0, 1] * pb[1] + r[0, 2] * pb[2]
    ay = r[1, 0] * pb[0] + r[1, 1] * pb[1] + r[1, 2] * pb[2]
    az = r[2, 0] * pb[0] + r[2, 1] * pb[1] + r[2, 2] * pb[2]
    w[3] += ay * w[2] - az * w[1]
    w[4] += az * w[0] - ax * w[2]
    w[5] += ax * w[1] - ay * w[0]
    # The lateral load at the yoke: body-frame moment (-l sin theta, 0, -l cos theta) F_y about the pivot.
    fy = r[0, 1] * w[0] + r[1, 1] * w[1] + r[2, 1] * w[2]
    mx, mz = -m.yoke_m * math.sin(th) * fy, -m.yoke_m * math.cos(th) * fy
    for i in range(3):
        w[3 + i] += r[i, 0] * mx + r[i, 2] * mz
    _hook_point(m, x, r, th, om, math.cos(psi), math.sin(psi), psi_rate, m.point_m, dt, st.point)
    hook_throat(m, st, x, r)


@njit(cache=True, inline="always")
def lumped_hook_stress_Pa(m, st):
    """The hook's largest stress [Pa] (hook_stress.py) over its last step, under that step's swings
    and loads."""
    return hook_stress_Pa(m.stress, st.stress_work, st.stress_inputs)


@njit(cache=True, inline="always")
def hook_throat(m, st, x, r):
    """st.throat: the throat's position and velocity (frame) on the airframe x with attitude r."""
    a = st.angle
    _hook_point(m, x, r, a[0], a[1], math.cos(a[2]), math.sin(a[2]), a[3], m.throat_m, 0.0, st.throat)
