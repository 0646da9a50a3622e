"""Torsion spring-damper about an axis between two 6-dof nodes (a hinge's spring and damper in angle:
the hook's hold-down damper, its lateral centring spring).

The axis e = Q_a a and the reference directions r_a = Q_a r, r_b = Q_b r (a, r given in the global
frame at the start, when every rotation is the identity) give the relative angle
theta = atan2((r_a x r_b) . e, r_a . r_b). The moment M = M_s(theta) + c (omega_b - omega_a) . e
(M_s a piecewise-linear table: preload, stops) acts as -M e on b and +M e on a. The tangent keeps the
axial part, k e e^T and c e e^T, and leaves out the terms of the turning axis (the residual is
exact, Newton converges a little slower). Diagnostics: angle, moment.
"""

import math

from numba import njit

from .rigid_body import add_block_dofs, node_rotation
from .spring import table_value

N_TORSION_OUT = 2


@njit(cache=True)
def torsion_springs_assemble(model, st, u, v, f, matrix, ck, cc):
    """Add the torsion springs' moments to f and ck K + cc C to matrix. Returns (energy, power)."""
    ts = model.torsion_springs
    w, qa, qb, blk = st.elem_rot[0], st.elem_rot[1], st.elem_rot[2], st.elem_rot[3]
    energy, power = 0.0, 0.0
    for k in range(ts.nodes.shape[0]):
        a, b = ts.nodes[k, 0], ts.nodes[k, 1]
        da, db = model.dof[a], model.dof[b]
        node_rotation(model, st, u, a, w, qa)
        node_rotation(model, st, u, b, w, qb)
        ax, rf = ts.axis[k], ts.ref[k]
        e = (qa[0, 0] * ax[0] + qa[0, 1] * ax[1] + qa[0, 2] * ax[2],
             qa[1, 0] * ax[0] + qa[1, 1] * ax[1] + qa[1, 2] * ax[2],
             qa[2, 0] * ax[0] + qa[2, 1] * ax[1] + qa[2, 2] * ax[2])
        ra = (qa[0, 0] * rf[0] + qa[0, 1] * rf[1] + qa[0, 2] * rf[2],
              qa[1, 0] * rf[0] + qa[1, 1] * rf[1] + qa[1, 2] * rf[2],
              qa[2, 0] * rf[0] + qa[2, 1] * rf[1] + qa[2, 2] * rf[2])
        rb = (qb[0, 0] * rf[0] + qb[0, 1] * rf[1] + qb[0, 2] * rf[2],
              qb[1, 0] * rf[0] + qb[1, 1] * rf[1] + qb[1, 2] * rf[2],
              qb[2, 0] * rf[0] + qb[2, 1] * rf[1] + qb[2, 2] * rf[2])
        cr = (ra[1] * rb[2] - ra[2] * rb[1], ra[2] * rb[0] - ra[0] * rb[2], ra[0] * rb[1] - ra[1] * rb[0])
        theta = math.atan2(cr[0] * e[0] + cr[1] * e[1] + cr[2] * e[2], ra[0] * rb[0] + ra[1] * rb[1] + ra[2] * rb[2])
        rate = ((v[db[3]] - v[da[3]]) * e[0] + (v[db[4]] - v[da[4]]) * e[1] + (v[db[5]] - v[da[5]]) * e[2])
        ms, ks, es = table_value(ts.table_x[k], ts.table_m[k], ts.table_len[k], theta)
        c = ts.damping[k]
        moment = ms + c * rate
        st.torsion_out[k, 0], st.torsion_out[k, 1] = theta, moment
        energy += es
        power += c * rate * rate
        for i in range(3):
            f[db[3 + i]] += moment * e[i]
            f[da[3 + i]] -= moment * e[i]
        if ck == 0.0 and cc == 0.0:
            continue
        for i in range(3):
            for j in range(3):
                blk[i, j] = (ck * ks + cc * c) * e[i] * e[j]
        add_block_dofs(model, matrix, db[3], db[3], blk, 1.0)
        add_block_dofs(model, matrix, da[3], da[3], blk, 1.0)
        add_block_dofs(model, matrix, db[3], da[3], blk, -1.0)
        add_block_dofs(model, matrix, da[3], db[3], blk, -1.0)
    return energy, power
