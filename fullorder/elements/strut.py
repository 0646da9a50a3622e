"""Oleo-pneumatic shock strut between a rigid body (the airframe) and a wheel axle node.

The strut's axis e = Q a and its top point p_A = x_B + Q r turn with the body (Q its rotation). With
d = x_W - p_A the axle's offset, l = d . e its length along the axis and s = L_ext - l the stroke
(compression positive), the axle is held on the axis by a penalty spring-damper on the transverse
offset g = d - l e (force k g + c dg/dt: a prismatic joint). Along the axis (compression positive,
Milwitzky & Cook, NACA TR-1154):
  gas    F_a = P_0 (h_0 / (h_0 - s))^n            polytropic air spring, h_0 = V_0 / A_a
  oil    F_h = K_h(s) ds/dt |ds/dt| (x r_reb when extending), K_h = rho A_h^3 / (2 C_d^2 A_n(s)^2)
  seals and bearings  F_f = (F_seal + mu_b |F_perp|) (ds/dt) / sqrt((ds/dt)^2 + v_f^2)
  stops  k_stop s for s < 0 (top-out), k_stop (s - S) for s > S (bottoming).
The wheel gets F e - F_perp, the body the opposite at p_A. The 18 x 18 tangent (body position, body
rotation increment, axle position; and their rates) is a central difference of the strut's force.
Diagnostics per strut: stroke, stroke rate, axial force, gas force, oil (buffer hydraulic) force,
friction force.
"""

import math

from numba import njit

from .rotation import matmul3, rot_exp

N_STRUT_OUT = 6
_FD_STEP = 1e-7
# The columns of StrutSet.par (fullorder/model.py), per strut: the top relative to the body node [m]
# and the unit axis, top to axle (global at the start); extended length [m], stroke [m], gas preload
# P_0 A_a [N], gas length V_0 / A_a [m], polytropic exponent, rebound ratio (the oil coefficient's
# multiplier while extending), seal friction [N], bearing friction (coefficient on the transverse
# force), friction velocity [m/s], lateral stiffness [N/m] and damping [N s/m] of the penalty holding
# the axle on the axis, stop stiffness [N/m]. One array rather than one per parameter: a compiled
# kernel pays a reference count for each array it takes from the group, and with one per parameter
# that was half of a call's time.
STRUT_PARAMETERS = ("top_x_m", "top_y_m", "top_z_m", "axis_x", "axis_y", "axis_z", "extended_length_m", "stroke_m",
                    "gas_preload_N", "gas_length_m", "gas_exponent", "rebound_ratio", "seal_friction_N",
                    "bearing_friction", "friction_velocity_mps", "lateral_stiffness_N_per_m",
                    "lateral_damping_N_s_per_m", "stop_stiffness_N_per_m")
(_TOP, _AXIS, _EXTENDED, _STROKE, _GAS_PRELOAD, _GAS_LENGTH, _GAS_EXPONENT, _REBOUND, _SEAL, _BEARING, _FRICTION_V,
 _LATERAL_K, _LATERAL_C, _STOP_K) = 0, 3, *range(6, 18)


@njit(cache=True, inline="always")
def _oil_coefficient(xs, cs, n, s):
    i = 0
    while i < n - 2 and xs[i + 1] < s:
        i += 1
    w = (s - xs[i]) / (xs[i + 1] - xs[i])
    w = min(1.0, max(0.0, w))
    return (1.0 - w) * cs[i] + w * cs[i + 1]


@njit(cache=True, inline="always")
def strut_force(sg, k, pos, vel, qn, w, q, out, diag):
    """Strut k of the group sg (model.struts): force on the body out[0:3], moment on the body out[3:6],
    force on the axle out[6:9] (the order of the stacked positions: body x, body rotation increment,
    axle x) from the positions and rates. Returns (energy, power)."""
    par = sg.par[k]
    rot_exp(pos[3], pos[4], pos[5], w)
    matmul3(w, qn, q)
    r0 = q[0, 0] * par[_TOP] + q[0, 1] * par[_TOP + 1] + q[0, 2] * par[_TOP + 2]
    r1 = q[1, 0] * par[_TOP] + q[1, 1] * par[_TOP + 1] + q[1, 2] * par[_TOP + 2]
    r2 = q[2, 0] * par[_TOP] + q[2, 1] * par[_TOP + 1] + q[2, 2] * par[_TOP + 2]
    e0 = q[0, 0] * par[_AXIS] + q[0, 1] * par[_AXIS + 1] + q[0, 2] * par[_AXIS + 2]
    e1 = q[1, 0] * par[_AXIS] + q[1, 1] * par[_AXIS + 1] + q[1, 2] * par[_AXIS + 2]
    e2 = q[2, 0] * par[_AXIS] + q[2, 1] * par[_AXIS + 1] + q[2, 2] * par[_AXIS + 2]
    om0, om1, om2 = vel[3], vel[4], vel[5]
    d0, d1, d2 = pos[6] - pos[0] - r0, pos[7] - pos[1] - r1, pos[8] - pos[2] - r2
    # Velocity of the axle relative to the strut top, and the axis' rate omega x e.
    dd0 = vel[6] - (vel[0] + om1 * r2 - om2 * r1)
    dd1 = vel[7] - (vel[1] + om2 * r0 - om0 * r2)
    dd2 = vel[8] - (vel[2] + om0 * r1 - om1 * r0)
    ed0, ed1, ed2 = om1 * e2 - om2 * e1, om2 * e0 - om0 * e2, om0 * e1 - om1 * e0
    length = d0 * e0 + d1 * e1 + d2 * e2
    ldot = dd0 * e0 + dd1 * e1 + dd2 * e2 + d0 * ed0 + d1 * ed1 + d2 * ed2
    s, sdot = par[_EXTENDED] - length, -ldot
    g0, g1, g2 = d0 - length * e0, d1 - length * e1, d2 - length * e2
    gd0 = dd0 - ldot * e0 - length * ed0
    gd1 = dd1 - ldot * e1 - length * ed1
    gd2 = dd2 - ldot * e2 - length * ed2
    kl, cl = par[_LATERAL_K], par[_LATERAL_C]
    p0, p1, p2 = kl * g0 + cl * gd0, kl * g1 + cl * gd1, kl * g2 + cl * gd2
    h0, ng = par[_GAS_LENGTH], par[_GAS_EXPONENT]
    s_gas = min(s, 0.98 * h0)
    ratio = h0 / (h0 - s_gas)
    gas = par[_GAS_PRELOAD] * ratio ** ng
    energy = par[_GAS_PRELOAD] * h0 * (ratio ** (ng - 1.0) - 1.0) / (ng - 1.0) if ng != 1.0 else (
        par[_GAS_PRELOAD] * h0 * math.log(ratio))
    kh = _oil_coefficient(sg.oil_stroke[k], sg.oil_coefficient[k], sg.oil_len[k], s)
    oil = kh * sdot * abs(sdot) * (par[_REBOUND] if sdot < 0.0 else 1.0)
    perp = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    vf = par[_FRICTION_V]
    fric = (par[_SEAL] + par[_BEARING] * perp) * sdot / math.sqrt(sdot * sdot + vf * vf)
    stop = 0.0
    ks = par[_STOP_K]
    if s < 0.0:
        stop = ks * s
        energy += 0.5 * ks * s * s
    elif s > par[_STROKE]:
        stop = ks * (s - par[_STROKE])
        energy += 0.5 * ks * (s - par[_STROKE]) ** 2
    energy += 0.5 * kl * (g0 * g0 + g1 * g1 + g2 * g2)
    axial = gas + oil + fric + stop
    fw0, fw1, fw2 = axial * e0 - p0, axial * e1 - p1, axial * e2 - p2
    out[6], out[7], out[8] = fw0, fw1, fw2
    out[0], out[1], out[2] = -fw0, -fw1, -fw2
    out[3] = -(r1 * fw2 - r2 * fw1)
    out[4] = -(r2 * fw0 - r0 * fw2)
    out[5] = -(r0 * fw1 - r1 * fw0)
    diag[0], diag[1], diag[2], diag[3], diag[4], diag[5] = s, sdot, axial, gas, oil, fric
    power = (oil + fric) * sdot + cl * (gd0 * gd0 + gd1 * gd1 + gd2 * gd2)
    return energy, power


@njit(cache=True, inline="always")
def _strut_dofs(model, k, slot):
    """Global dof of input slot 0..8 (body x, body rotation, axle x)."""
    sg = model.struts
    if slot < 6:
        return model.dof[sg.nodes[k, 0], slot]
    return model.dof[sg.nodes[k, 1], slot - 6]


@njit(cache=True)
def struts_assemble(model, st, u, v, f, matrix, ck, cc):
    """Add the struts' internal forces to f and ck K + cc C to matrix. Returns (energy, power)."""
    sg = model.struts
    wk = st.elem_work
    pos, vel, frc, fp, fm, dg = wk[0:9], wk[9:18], wk[18:27], wk[27:36], wk[36:45], wk[45:51]
    w, q = st.elem_rot[0], st.elem_rot[1]
    energy, power = 0.0, 0.0
    band = model.band
    for k in range(sg.nodes.shape[0]):
        body = sg.nodes[k, 0]
        qn = st.rot[body]
        for m in range(9):
            d = _strut_dofs(model, k, m)
            pos[m] = (u[d] - st.u_n[d]) if 3 <= m < 6 else model.x0[sg.nodes[k, m // 6], m % 3] + u[d]
            vel[m] = v[d]
        e, p = strut_force(sg, k, pos, vel, qn, w, q, frc, st.strut_out[k])
        energy += e
        power += p
        for m in range(9):
            f[_strut_dofs(model, k, m)] -= frc[m]
        if ck == 0.0 and cc == 0.0:
            continue
        for j in range(9):
            pc = model.free_index[_strut_dofs(model, k, j)]
            if pc < 0:
                continue
            for kind in range(2):
                coef = ck if kind == 0 else cc
                if coef == 0.0:
                    continue
                arr = pos if kind == 0 else vel
                keep = arr[j]
                arr[j] = keep + _FD_STEP
                strut_force(sg, k, pos, vel, qn, w, q, fp, dg)
                arr[j] = keep - _FD_STEP
                strut_force(sg, k, pos, vel, qn, w, q, fm, dg)
                arr[j] = keep
                for m in range(9):
                    pr = model.free_index[_strut_dofs(model, k, m)]
                    if pr < 0 or abs(pr - pc) > band:
                        continue
                    matrix[band + pr - pc, pc] -= coef * (fp[m] - fm[m]) / (2.0 * _FD_STEP)
    return energy, power
