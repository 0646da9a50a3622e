"""Aerodynamic surrogate (compiled): coefficient tables interpolated over angle of attack, sideslip
and control deflections, plus rate derivatives (paper Eq. 2 structure).

C_k = C0_k(alpha, beta) + sum_j dC_k,j(alpha, delta_j) + C_k,p(alpha) p b/2V + C_k,q(alpha) q c/2V
      + C_k,r(alpha) r b/2V, for k in CD, CY, CL (stability axes) and Cl, Cm, Cn (body moments).
Controls j: equivalent elevator, aileron, equivalent rudder, DLC flap (rad).
"""

import math

from numba import njit

CD, CY, CL, CROLL, CPITCH, CYAW = 0, 1, 2, 3, 4, 5
N_COEF = 6
GRID_ALPHA, GRID_BETA, GRID_CONTROL0 = 0, 1, 2  # rows of AeroModel.grids
MIN_AIRSPEED_MPS = 1.0  # reference speed floor for the non-dimensional rates


@njit(cache=True, inline="always")
def bracket(grids, lengths, row, x):
    """Index i and weight w with x ~ (1 - w) g[i] + w g[i + 1] on grid `row` (its first lengths[row]
    entries); clamped at both ends."""
    n = lengths[row]
    if x <= grids[row, 0]:
        return 0, 0.0
    if x >= grids[row, n - 1]:
        return n - 2, 1.0
    i = 0
    while grids[row, i + 1] < x:
        i += 1
    return i, (x - grids[row, i]) / (grids[row, i + 1] - grids[row, i])


@njit(cache=True, inline="always")
def coefficients(aero, alpha, beta, surfaces, p_hat, q_hat, r_hat, out):
    """Write the six coefficients into `out` for angles and non-dimensional rates."""
    ia, wa = bracket(aero.grids, aero.grid_len, GRID_ALPHA, alpha)
    ib, wb = bracket(aero.grids, aero.grid_len, GRID_BETA, beta)
    ua, ub = 1.0 - wa, 1.0 - wb
    base, rate = aero.base, aero.rate
    for k in range(N_COEF):
        c = (ua * (ub * base[k, ia, ib] + wb * base[k, ia, ib + 1])
             + wa * (ub * base[k, ia + 1, ib] + wb * base[k, ia + 1, ib + 1]))
        c += (ua * rate[0, k, ia] + wa * rate[0, k, ia + 1]) * p_hat
        c += (ua * rate[1, k, ia] + wa * rate[1, k, ia + 1]) * q_hat
        c += (ua * rate[2, k, ia] + wa * rate[2, k, ia + 1]) * r_hat
        out[k] = c
    t = aero.control
    for j in range(4):
        idj, wd = bracket(aero.grids, aero.grid_len, GRID_CONTROL0 + j, surfaces[j])
        ud = 1.0 - wd
        for k in range(N_COEF):
            out[k] += (ua * (ud * t[j, k, ia, idj] + wd * t[j, k, ia, idj + 1])
                       + wa * (ud * t[j, k, ia + 1, idj] + wd * t[j, k, ia + 1, idj + 1]))


@njit(cache=True, inline="always")
def air_angles(u, v, w):
    """(airspeed [m/s], alpha [rad], beta [rad]) of the body-frame air-relative velocity."""
    speed = math.sqrt(u * u + v * v + w * w)
    alpha = math.atan2(w, u)
    beta = math.asin(min(1.0, max(-1.0, v / speed))) if speed > 1e-9 else 0.0
    return speed, alpha, beta


@njit(cache=True, inline="always")
def aero_wrench(aero, density, u, v, w, p, q, r, surfaces, coef, wrench):
    """Aerodynamic force and moment (body frame, about the CG) into wrench (6) from the air-relative
    body velocity (u, v, w) and body rates. coef: scratch (6). Returns (airspeed, alpha, beta)."""
    speed, alpha, beta = air_angles(u, v, w)
    v_ref = max(speed, MIN_AIRSPEED_MPS)
    half_b = 0.5 * aero.span / v_ref
    coefficients(aero, alpha, beta, surfaces, p * half_b, q * 0.5 * aero.chord / v_ref, r * half_b, coef)
    qs = 0.5 * density * speed * speed * aero.area
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    drag, side, lift = qs * coef[CD], qs * coef[CY], qs * coef[CL]
    # Drag along -V; lift normal to V in the body x-z plane; side force along body y.
    wrench[0] = -drag * ca * cb + lift * sa
    wrench[1] = -drag * sb + side
    wrench[2] = -drag * sa * cb - lift * ca
    wrench[3] = qs * aero.span * coef[CROLL]
    wrench[4] = qs * aero.chord * coef[CPITCH]
    wrench[5] = qs * aero.span * coef[CYAW]
    return speed, alpha, beta
