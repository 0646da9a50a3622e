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
MIN_AIRSPEED_MPS = 1.0  # below this the aerodynamic forces are faded out


@njit(cache=True)
def bracket(grid, n, x):
    """Index i and weight w such that x ~ (1 - w) grid[i] + w grid[i + 1]; clamped at both ends."""
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[n - 1]:
        return n - 2, 1.0
    i = 0
    while grid[i + 1] < x:
        i += 1
    return i, (x - grid[i]) / (grid[i + 1] - grid[i])


@njit(cache=True)
def coefficients(aero, alpha, beta, surfaces, p_hat, q_hat, r_hat, out):
    """Write the six coefficients into `out` for angles and non-dimensional rates."""
    ia, wa = bracket(aero.alpha_grid, aero.alpha_grid.shape[0], alpha)
    ib, wb = bracket(aero.beta_grid, aero.beta_grid.shape[0], beta)
    for k in range(N_COEF):
        t = aero.base[k]
        c = ((1.0 - wa) * ((1.0 - wb) * t[ia, ib] + wb * t[ia, ib + 1])
             + wa * ((1.0 - wb) * t[ia + 1, ib] + wb * t[ia + 1, ib + 1]))
        r = aero.rate[:, k]
        c += ((1.0 - wa) * r[0, ia] + wa * r[0, ia + 1]) * p_hat
        c += ((1.0 - wa) * r[1, ia] + wa * r[1, ia + 1]) * q_hat
        c += ((1.0 - wa) * r[2, ia] + wa * r[2, ia + 1]) * r_hat
        out[k] = c
    for j in range(4):
        idj, wd = bracket(aero.control_grid[j], aero.control_grid_len[j], surfaces[j])
        for k in range(N_COEF):
            t = aero.control[j, k]
            out[k] += ((1.0 - wa) * ((1.0 - wd) * t[ia, idj] + wd * t[ia, idj + 1])
                       + wa * ((1.0 - wd) * t[ia + 1, idj] + wd * t[ia + 1, idj + 1]))


@njit(cache=True)
def air_angles(v_air_b):
    """(airspeed [m/s], alpha [rad], beta [rad]) of the body-frame air-relative velocity."""
    u, v, w = v_air_b[0], v_air_b[1], v_air_b[2]
    speed = math.sqrt(u * u + v * v + w * w)
    alpha = math.atan2(w, u)
    beta = math.asin(min(1.0, max(-1.0, v / speed))) if speed > 1e-9 else 0.0
    return speed, alpha, beta


@njit(cache=True)
def aero_wrench(aero, density, v_air_b, omega_b, surfaces, coef, force_b, moment_b):
    """Aerodynamic force and moment (body frame, about the CG) into force_b, moment_b.

    coef: scratch (6), left holding the coefficients. Returns (airspeed, alpha, beta).
    """
    speed, alpha, beta = air_angles(v_air_b)
    v_ref = max(speed, MIN_AIRSPEED_MPS)
    half_b = 0.5 * aero.span / v_ref
    coefficients(aero, alpha, beta, surfaces, omega_b[0] * half_b,
                 omega_b[1] * 0.5 * aero.chord / v_ref, omega_b[2] * half_b, coef)
    qs = 0.5 * density * speed * speed * aero.area
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    drag, side, lift = qs * coef[CD], qs * coef[CY], qs * coef[CL]
    # Drag along -V; lift normal to V in the body x-z plane; side force along body y.
    force_b[0] = -drag * ca * cb + lift * sa
    force_b[1] = -drag * sb + side
    force_b[2] = -drag * sa * cb - lift * ca
    moment_b[0] = qs * aero.span * coef[CROLL]
    moment_b[1] = qs * aero.chord * coef[CPITCH]
    moment_b[2] = qs * aero.span * coef[CYAW]
    return speed, alpha, beta
