"""Rigid bodies on 6-dof nodes: rotational inertia with the gyroscopic term, and the joints that tie
a body to other nodes (spherical, revolute) by penalty.

A body's translational mass is the node's lumped mass; its rotational inertia J (body frame, about
the node) turns with the node: J_s = Q J Q^T with Q = exp(dtheta) Q_n. Its inertial moment is
I = J_s alpha + omega x (J_s omega), with omega, alpha the node's rotational velocity and
acceleration (spatial). It enters the balance like M a does (weighted by the alpha_m of the
generalized-alpha methods), its tangent c_m J_s + c_g ([omega]x J_s - [J_s omega]x).

Joints are penalty springs and dampers (stiffness k, damping c) on the constraint: a spherical joint
holds the node at the body point x_B + Q r (force k g + c g'), a revolute joint also aligns the
node's axis Q_N a_n with the body's axis Q a_b (energy k_r (1 - e_b . e_n)), leaving the rotation
about it free. A penalty joint is as stiff as k: choose k a few orders above the structure it holds.
"""

import numpy as np
from numba import njit

from .rotation import matmul3, rot_exp, rot_tangent


@njit(cache=True, inline="always")
def add_block_dofs(model, matrix, da, db, blk, sign):
    """matrix[da:da+3, db:db+3] += sign blk for the free dofs (da, db: first global dof of each block)."""
    band = model.band
    for r in range(3):
        pr = model.free_index[da + r]
        if pr < 0:
            continue
        for c in range(3):
            pc = model.free_index[db + c]
            if pc < 0 or abs(pr - pc) > band:
                continue
            matrix[band + pr - pc, pc] += sign * blk[r, c]


@njit(cache=True, inline="always")
def _skew(x, out):
    out[0, 0], out[0, 1], out[0, 2] = 0.0, -x[2], x[1]
    out[1, 0], out[1, 1], out[1, 2] = x[2], 0.0, -x[0]
    out[2, 0], out[2, 1], out[2, 2] = -x[1], x[0], 0.0


@njit(cache=True, inline="always")
def node_rotation(model, st, u, node, w, out):
    """Current rotation of a 6-dof node: exp(u_rot - u_rot_n) Q_n. w: (3, 3) scratch."""
    d = model.dof[node]
    rot_exp(u[d[3]] - st.u_n[d[3]], u[d[4]] - st.u_n[d[4]], u[d[5]] - st.u_n[d[5]], w)
    matmul3(w, st.rot[node], out)


@njit(cache=True)
def rigid_inertia(model, st, u, v, a, out, scale, matrix, cm, cg):
    """out[rotation dofs] = I = J_s alpha + omega x J_s omega for every body, scale[rotation dofs] =
    |J_s alpha| + |omega x J_s omega| (the size of the terms, which cancel in free rotation);
    matrix += cm J_s + cg ([omega]x J_s - [J_s omega]x) when cm or cg != 0. Returns the rotational
    kinetic energy."""
    rb = model.rigid
    w = st.rigid_work
    energy = 0.0
    for k in range(rb.nodes.shape[0]):
        node = rb.nodes[k]
        d = model.dof[node]
        q, js, tmp, sk1, sk2 = w[0], w[1], w[2], w[3], w[4]
        node_rotation(model, st, u, node, tmp, q)
        matmul3(q, rb.inertia[k], tmp)
        for i in range(3):
            for j in range(3):
                js[i, j] = tmp[i, 0] * q[j, 0] + tmp[i, 1] * q[j, 1] + tmp[i, 2] * q[j, 2]
        om = (v[d[3]], v[d[4]], v[d[5]])
        al = (a[d[3]], a[d[4]], a[d[5]])
        h = st.rigid_vec[0:3]
        for i in range(3):
            h[i] = js[i, 0] * om[0] + js[i, 1] * om[1] + js[i, 2] * om[2]
        energy += 0.5 * (om[0] * h[0] + om[1] * h[1] + om[2] * h[2])
        gyro = (om[1] * h[2] - om[2] * h[1], om[2] * h[0] - om[0] * h[2], om[0] * h[1] - om[1] * h[0])
        for i in range(3):
            ja = js[i, 0] * al[0] + js[i, 1] * al[1] + js[i, 2] * al[2]
            out[d[3 + i]] += ja + gyro[i]
            scale[d[3 + i]] = abs(ja) + abs(gyro[i])
        if cm == 0.0 and cg == 0.0:
            continue
        om_v = st.rigid_vec[3:6]
        om_v[0], om_v[1], om_v[2] = om[0], om[1], om[2]
        _skew(om_v, sk1)
        _skew(h, sk2)
        for i in range(3):
            for j in range(3):
                acc = sk1[i, 0] * js[0, j] + sk1[i, 1] * js[1, j] + sk1[i, 2] * js[2, j]
                tmp[i, j] = cm * js[i, j] + cg * (acc - sk2[i, j])
        add_block_dofs(model, matrix, d[3], d[3], tmp, 1.0)
    return energy


@njit(cache=True)
def joints_assemble(model, st, u, v, f, matrix, ck, cc):
    """Add the joints' internal forces to f and ck K + cc C to matrix. Returns (stored energy,
    dissipated power)."""
    jt = model.joints
    w, vec = st.rigid_work, st.rigid_vec
    energy, power = 0.0, 0.0
    for k in range(jt.nodes.shape[0]):
        body, node = jt.nodes[k, 0], jt.nodes[k, 1]
        db, dn = model.dof[body], model.dof[node]
        q, tmp, sp, sf, so, blk = w[0], w[1], w[2], w[3], w[4], w[5]
        node_rotation(model, st, u, body, tmp, q)
        p = vec[0:3]
        for i in range(3):
            p[i] = q[i, 0] * jt.offset[k, 0] + q[i, 1] * jt.offset[k, 1] + q[i, 2] * jt.offset[k, 2]
        om = (v[db[3]], v[db[4]], v[db[5]])
        kp, cp = jt.stiffness[k], jt.damping[k]
        g, gd, fv = vec[3:6], vec[6:9], vec[9:12]
        for i in range(3):
            g[i] = model.x0[node, i] + u[dn[i]] - (model.x0[body, i] + u[db[i]]) - p[i]
        cr = (om[1] * p[2] - om[2] * p[1], om[2] * p[0] - om[0] * p[2], om[0] * p[1] - om[1] * p[0])
        for i in range(3):
            gd[i] = v[dn[i]] - v[db[i]] - cr[i]
            fv[i] = kp * g[i] + cp * gd[i]
        energy += 0.5 * kp * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2])
        power += cp * (gd[0] * gd[0] + gd[1] * gd[1] + gd[2] * gd[2])
        mom = (p[1] * fv[2] - p[2] * fv[1], p[2] * fv[0] - p[0] * fv[2], p[0] * fv[1] - p[1] * fv[0])
        for i in range(3):
            f[dn[i]] += fv[i]
            f[db[i]] -= fv[i]
            f[db[3 + i]] -= mom[i]
        if ck != 0.0 or cc != 0.0:
            _skew(p, sp)
            _skew(fv, sf)
            om_v = vec[12:15]
            om_v[0], om_v[1], om_v[2] = om[0], om[1], om[2]
            _skew(om_v, so)
            # dF/dx_N = k I, dF/dx_B = -k I, dF/dtheta = k [p]x + c [omega]x [p]x ;
            # dF/dv_N = c I, dF/dv_B = -c I, dF/domega = c [p]x.
            # Moment rows (f_int_Brot = -p x F): d/dtheta = -([F]x [p]x + [p]x dF/dtheta), d/dy = -[p]x dF/dy.
            for i in range(3):
                for j in range(3):
                    eye = 1.0 if i == j else 0.0
                    blk[i, j] = (ck * kp + cc * cp) * eye
            add_block_dofs(model, matrix, dn[0], dn[0], blk, 1.0)
            add_block_dofs(model, matrix, dn[0], db[0], blk, -1.0)
            add_block_dofs(model, matrix, db[0], dn[0], blk, -1.0)
            add_block_dofs(model, matrix, db[0], db[0], blk, 1.0)
            # dF/dtheta and dF/domega combined: t = ck (k [p]x + c [omega]x [p]x) T_B + cc c [p]x, with T_B
            # the exponential map's tangent: the body's rotation dofs are a rotation vector.
            tb = w[6]
            rot_tangent(u[db[3]] - st.u_n[db[3]], u[db[4]] - st.u_n[db[4]], u[db[5]] - st.u_n[db[5]], tb)
            spt = w[7]
            for i in range(3):
                for j in range(3):
                    wp = so[i, 0] * sp[0, j] + so[i, 1] * sp[1, j] + so[i, 2] * sp[2, j]
                    blk[i, j] = kp * sp[i, j] + cp * wp
            t = tmp
            for i in range(3):
                for j in range(3):
                    t[i, j] = (ck * (blk[i, 0] * tb[0, j] + blk[i, 1] * tb[1, j] + blk[i, 2] * tb[2, j])
                               + cc * cp * sp[i, j])
                    spt[i, j] = sp[i, 0] * tb[0, j] + sp[i, 1] * tb[1, j] + sp[i, 2] * tb[2, j]
            add_block_dofs(model, matrix, dn[0], db[3], t, 1.0)
            add_block_dofs(model, matrix, db[0], db[3], t, -1.0)
            # Moment rows: -[p]x (dF/dx_N) etc.: -[p]x (ck k + cc c) for x_N, + for x_B.
            for i in range(3):
                for j in range(3):
                    blk[i, j] = -(ck * kp + cc * cp) * sp[i, j]
            add_block_dofs(model, matrix, db[3], dn[0], blk, 1.0)
            add_block_dofs(model, matrix, db[3], db[0], blk, -1.0)
            # Moment row, rotation column: -(ck [F]x [p]x T_B + [p]x t).
            for i in range(3):
                for j in range(3):
                    fp = sf[i, 0] * spt[0, j] + sf[i, 1] * spt[1, j] + sf[i, 2] * spt[2, j]
                    pt = sp[i, 0] * t[0, j] + sp[i, 1] * t[1, j] + sp[i, 2] * t[2, j]
                    blk[i, j] = -(ck * fp + pt)
            add_block_dofs(model, matrix, db[3], db[3], blk, 1.0)
        # Revolute: align the node's axis with the body's (energy k_r (1 - e_b . e_n)).
        kr = jt.axis_stiffness[k]
        if kr == 0.0:
            continue
        qn = w[6]
        node_rotation(model, st, u, node, w[7], qn)
        eb, en = vec[15:18], vec[18:21]
        for i in range(3):
            eb[i] = q[i, 0] * jt.axis_body[k, 0] + q[i, 1] * jt.axis_body[k, 1] + q[i, 2] * jt.axis_body[k, 2]
            en[i] = qn[i, 0] * jt.axis_node[k, 0] + qn[i, 1] * jt.axis_node[k, 1] + qn[i, 2] * jt.axis_node[k, 2]
        energy += kr * (1.0 - (eb[0] * en[0] + eb[1] * en[1] + eb[2] * en[2]))
        cx = (eb[1] * en[2] - eb[2] * en[1], eb[2] * en[0] - eb[0] * en[2], eb[0] * en[1] - eb[1] * en[0])
        for i in range(3):
            f[dn[3 + i]] += kr * cx[i]
            f[db[3 + i]] -= kr * cx[i]
        if ck != 0.0:
            seb, sen = w[8], w[9]
            _skew(eb, seb)
            _skew(en, sen)
            # d(kr eb x en)/dtheta_N = -kr [eb]x [en]x T_N ; /dtheta_B = kr [en]x [eb]x T_B.
            tn, tb = w[3], w[4]
            rot_tangent(u[dn[3]] - st.u_n[dn[3]], u[dn[4]] - st.u_n[dn[4]], u[dn[5]] - st.u_n[dn[5]], tn)
            rot_tangent(u[db[3]] - st.u_n[db[3]], u[db[4]] - st.u_n[db[4]], u[db[5]] - st.u_n[db[5]], tb)
            a1, a2 = w[0], w[1]
            for i in range(3):
                for j in range(3):
                    a1[i, j] = seb[i, 0] * sen[0, j] + seb[i, 1] * sen[1, j] + seb[i, 2] * sen[2, j]
                    a2[i, j] = sen[i, 0] * seb[0, j] + sen[i, 1] * seb[1, j] + sen[i, 2] * seb[2, j]
            for i in range(3):
                for j in range(3):
                    w[10][i, j] = -ck * kr * (a1[i, 0] * tn[0, j] + a1[i, 1] * tn[1, j] + a1[i, 2] * tn[2, j])
                    w[11][i, j] = ck * kr * (a2[i, 0] * tb[0, j] + a2[i, 1] * tb[1, j] + a2[i, 2] * tb[2, j])
            add_block_dofs(model, matrix, dn[3], dn[3], w[10], 1.0)
            add_block_dofs(model, matrix, dn[3], db[3], w[11], 1.0)
            add_block_dofs(model, matrix, db[3], dn[3], w[10], -1.0)
            add_block_dofs(model, matrix, db[3], db[3], w[11], -1.0)
    return energy, power


@njit(cache=True)
def rigid_initial_accel(model, st):
    """Angular accelerations of the rigid bodies from J_s alpha = M_ext - M_int - omega x J_s omega."""
    rb = model.rigid
    w = st.rigid_work
    for k in range(rb.nodes.shape[0]):
        d = model.dof[rb.nodes[k]]
        q, js, tmp = w[0], w[1], w[2]
        node_rotation(model, st, st.u, rb.nodes[k], tmp, q)
        matmul3(q, rb.inertia[k], tmp)
        for i in range(3):
            for j in range(3):
                js[i, j] = tmp[i, 0] * q[j, 0] + tmp[i, 1] * q[j, 1] + tmp[i, 2] * q[j, 2]
        om = np.array([st.v[d[3]], st.v[d[4]], st.v[d[5]]])
        h = js @ om
        rhs = np.array([st.f_ext[d[3 + i]] - st.f_int[d[3 + i]] for i in range(3)]) - np.cross(om, h)
        alpha = np.linalg.solve(js.copy(), rhs)
        for i in range(3):
            st.a[d[3 + i]] = alpha[i]
