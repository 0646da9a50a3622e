"""3D corotational beam (Crisfield's element frame, Euler-Bernoulli local law): axial, torsional and
bending stiffness, for the deck pendant, the hook shank and the Y-frame.

Node rotations are carried multiplicatively: a 6-dof node's rotation is Q = exp(dtheta) Q_n, with
dtheta the spatial rotation vector accumulated over the step (the Newton unknowns are its
increments). Each end's triad T = Q R0 starts as the element's initial frame R0. The corotated frame
R_e is the mean of the two end triads turned so that its first axis lies along the chord; the local
deformations are d = (l - L0, log(R_e^T T_i), log(R_e^T T_j)), and the local law is the linear beam
f_l = K_l d (EA/L0; GJ/L0 in torsion; EI/L0 [4 2; 2 4] in bending about each local axis).
The global internal force is J^T f_l with J = dd/dq, and the tangent its derivative; both J and the
tangent are taken by central differences (J to 1e-10, the tangent to ~1e-6 relative), which is
simpler and far less error-prone than the closed form and converges Newton the same way. A beam
built with exact_tangent=False takes the cheaper tangent J^T K_l J + (N/l)(I - e e^T) on the end
translations (the material part and the string's geometric stiffness; 24 times fewer evaluations):
right for tension-dominated ropes, while the residual stays exact, so only Newton's rate changes.
Stress at the section's extreme fibre: sigma = |N|/A + |M2| c3/I2 + |M3| c2/I3, tau = |T| max(c2, c3)/J,
von Mises sqrt(sigma^2 + 3 tau^2), the larger of the two ends.
"""

import math

from numba import njit

from .rotation import matmul3, matmul3_tn, rot_exp, rot_log

H_JAC = 1e-6      # step of the deformation Jacobian (m or rad)
H_TAN = 1e-6      # step of the tangent (m or rad)
N_BEAM_WORK = 12  # 3x3 work matrices


@njit(cache=True, inline="always")
def _deformation(q, qn_i, qn_j, r0, l0, w, d):
    """Local deformations d (7) from the stacked dofs q (12): x_i, dtheta_i, x_j, dtheta_j."""
    a, qi, ti, qj, tj, m = w[0], w[1], w[2], w[3], w[4], w[5]
    h, tb, ra, re, loc = w[6], w[7], w[8], w[9], w[10]
    rot_exp(q[3], q[4], q[5], a)
    matmul3(a, qn_i, qi)
    matmul3(qi, r0, ti)
    rot_exp(q[9], q[10], q[11], a)
    matmul3(a, qn_j, qj)
    matmul3(qj, r0, tj)
    e0, e1, e2 = q[6] - q[0], q[7] - q[1], q[8] - q[2]
    length = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    e0, e1, e2 = e0 / length, e1 / length, e2 / length
    # Mean triad: T_i exp(log(T_i^T T_j) / 2).
    matmul3_tn(ti, tj, m)
    phi = w[11][0]
    rot_log(m, phi)
    rot_exp(0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2], h)
    matmul3(ti, h, tb)
    # Turn the mean triad's first axis onto the chord by the smallest rotation.
    t0, t1, t2 = tb[0, 0], tb[1, 0], tb[2, 0]
    k0, k1, k2 = t1 * e2 - t2 * e1, t2 * e0 - t0 * e2, t0 * e1 - t1 * e0
    sk = math.sqrt(k0 * k0 + k1 * k1 + k2 * k2)
    ck = t0 * e0 + t1 * e1 + t2 * e2
    ang = math.atan2(sk, ck)
    s = ang / sk if sk > 1e-14 else 1.0
    rot_exp(k0 * s, k1 * s, k2 * s, ra)
    matmul3(ra, tb, re)
    d[0] = length - l0
    matmul3_tn(re, ti, loc)
    rot_log(loc, d[1:4])
    matmul3_tn(re, tj, loc)
    rot_log(loc, d[4:7])


@njit(cache=True, inline="always")
def _local_force(bm, k, d, out):
    """f_l = K_l d (7): axial force, end moments in the element frame."""
    l0 = bm.length[k]
    out[0] = bm.ea[k] / l0 * d[0]
    tors = bm.gj[k] / l0 * (d[4] - d[1])
    out[1], out[4] = -tors, tors
    c2, c3 = bm.ei2[k] / l0, bm.ei3[k] / l0
    out[2], out[5] = c2 * (4.0 * d[2] + 2.0 * d[5]), c2 * (2.0 * d[2] + 4.0 * d[5])
    out[3], out[6] = c3 * (4.0 * d[3] + 2.0 * d[6]), c3 * (2.0 * d[3] + 4.0 * d[6])


@njit(cache=True, inline="always")
def _global_force(bm, k, q, qn_i, qn_j, w, vec, out, jac):
    """Global internal force (12) = J^T K_l d at q, J into jac (7, 12); returns the strain energy.
    vec: (40,) scratch."""
    d, dp, dm, fl = vec[0:7], vec[7:14], vec[14:21], vec[21:28]
    r0, l0 = bm.frame[k], bm.length[k]
    _deformation(q, qn_i, qn_j, r0, l0, w, d)
    _local_force(bm, k, d, fl)
    energy = 0.0
    for m in range(7):
        energy += 0.5 * d[m] * fl[m]
    for j in range(12):
        keep = q[j]
        q[j] = keep + H_JAC
        _deformation(q, qn_i, qn_j, r0, l0, w, dp)
        q[j] = keep - H_JAC
        _deformation(q, qn_i, qn_j, r0, l0, w, dm)
        q[j] = keep
        s = 0.0
        for m in range(7):
            jac[m, j] = (dp[m] - dm[m]) / (2.0 * H_JAC)
            s += jac[m, j] * fl[m]
        out[j] = s
    return energy


@njit(cache=True, inline="always")
def _stress(bm, k, fl):
    sig_i = abs(fl[0]) / bm.area[k] + abs(fl[2]) * bm.c3[k] / bm.i2[k] + abs(fl[3]) * bm.c2[k] / bm.i3[k]
    sig_j = abs(fl[0]) / bm.area[k] + abs(fl[5]) * bm.c3[k] / bm.i2[k] + abs(fl[6]) * bm.c2[k] / bm.i3[k]
    tau = abs(fl[4]) * max(bm.c2[k], bm.c3[k]) / bm.j[k]
    sig = max(sig_i, sig_j)
    return math.sqrt(sig * sig + 3.0 * tau * tau)


@njit(cache=True, inline="always")
def max_stress_Pa(bm, end_forces):
    """The largest stress [Pa] of beams bm under their local end forces end_forces (n_beams, 7)
    [N, N m] (the stress law above)."""
    worst = 0.0
    for k in range(end_forces.shape[0]):
        worst = max(worst, _stress(bm, k, end_forces[k]))
    return worst


@njit(cache=True, inline="always")
def _fast_tangent(model, bm, k, di, dj, qv, jac, vec, matrix, ck):
    """ck (J^T K_l J + string geometric stiffness) into matrix (see the module docstring)."""
    band = model.band
    kj = vec[28:35]
    e0, e1, e2 = qv[6] - qv[0], qv[7] - qv[1], qv[8] - qv[2]
    length = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    e = (e0 / length, e1 / length, e2 / length)
    n_l = vec[21] / length  # axial force over length (vec[21:28] holds f_l)
    for col in range(12):
        pc = model.free_index[di[col] if col < 6 else dj[col - 6]]
        if pc < 0:
            continue
        _local_force(bm, k, jac[:, col], kj)
        for row in range(12):
            pr = model.free_index[di[row] if row < 6 else dj[row - 6]]
            if pr < 0 or abs(pr - pc) > band:
                continue
            s = 0.0
            for m in range(7):
                s += jac[m, row] * kj[m]
            if row % 6 < 3 and col % 6 < 3:
                r, c = row % 6, col % 6
                g = n_l * ((1.0 if r == c else 0.0) - e[r] * e[c])
                s += g if (row < 6) == (col < 6) else -g
            matrix[band + pr - pc, pc] += ck * s


@njit(cache=True)
def beams_assemble(model, u, u_n, qn, f, matrix, ck, force_out, stress_out, w, vec, qv, fa, fb, jac):
    """Add the beams' internal forces to f and ck K to matrix. qn: (n_nodes, 3, 3) rotations at the
    start of the step. w: (N_BEAM_WORK, 3, 3); vec: (40,); qv, fa, fb: (12,); jac: (7, 12). Returns
    strain energy."""
    bm = model.beams
    energy = 0.0
    band = model.band
    for k in range(bm.length.shape[0]):
        i, j = bm.nodes[k, 0], bm.nodes[k, 1]
        di, dj = model.dof[i], model.dof[j]
        for c in range(3):
            qv[c] = model.x0[i, c] + u[di[c]]
            qv[3 + c] = u[di[3 + c]] - u_n[di[3 + c]]
            qv[6 + c] = model.x0[j, c] + u[dj[c]]
            qv[9 + c] = u[dj[3 + c]] - u_n[dj[3 + c]]
        energy += _global_force(bm, k, qv, qn[i], qn[j], w, vec, fa, jac)
        fl = vec[21:28]
        for m in range(7):
            force_out[k, m] = fl[m]
        stress_out[k] = _stress(bm, k, fl)
        for c in range(6):
            f[di[c]] += fa[c]
            f[dj[c]] += fa[6 + c]
        if ck == 0.0:
            continue
        if not bm.exact_tangent[k]:
            _fast_tangent(model, bm, k, di, dj, qv, jac, vec, matrix, ck)
            continue
        for col in range(12):
            gcol = di[col] if col < 6 else dj[col - 6]
            pc = model.free_index[gcol]
            if pc < 0:
                continue
            keep = qv[col]
            qv[col] = keep + H_TAN
            _global_force(bm, k, qv, qn[i], qn[j], w, vec, fb, jac)
            qv[col] = keep - H_TAN
            _global_force(bm, k, qv, qn[i], qn[j], w, vec, fa, jac)
            qv[col] = keep
            for row in range(12):
                grow = di[row] if row < 6 else dj[row - 6]
                pr = model.free_index[grow]
                if pr < 0:
                    continue
                matrix[band + pr - pc, pc] += ck * (fb[row] - fa[row]) / (2.0 * H_TAN)
    return energy


@njit(cache=True)
def update_rotations(model, st):
    """After a converged step: carry each 6-dof node's rotation, Q_n <- exp(u_rot - u_rot_n) Q_n."""
    w = st.beam_work
    for node in range(model.x0.shape[0]):
        d = model.dof[node]
        if d[3] < 0:
            continue
        rot_exp(st.u[d[3]] - st.u_n[d[3]], st.u[d[4]] - st.u_n[d[4]], st.u[d[5]] - st.u_n[d[5]], w[0])
        matmul3(w[0], st.rot[node], w[1])
        st.rot[node] = w[1]
