"""A cable leaving node i over a fixed deck sheave and running on below deck, unfolded onto a line.

Below the deck the purchase cable runs through fairleads and the engine's reeving; unfolded, its
nodes move on one straight line (direction a, starting at P_0, the sheave's image). The element from
node i (the terminal above deck) over the sheave S to node j (the first node below deck) has the
length l = |x_i - S| + a . (x_j - P_0), so cable paid out over the sheave moves node j along the line
(l stays right when j passes P_0: the line is bookkeeping, not geometry). Tension-only with the bar's
damping ramp: N = EA (l - L0)/L0 + s c (dl/dt)/L0, s = min(1, strain/onset), N >= 0. With e the unit
vector from S to x_i: dl/dx_i = e, dl/dx_j = a, and the tangent is
K = (EA/L0 + dN/dl) g g^T + N/|x_i - S| (I - e e^T) on node i's block, g = (e; a); C = (s c/L0) g g^T.
"""

import math

from numba import njit

from .common import node_position
from .rigid_body import add_block_dofs


@njit(cache=True)
def sheave_cables_assemble(model, st, u, v, f, matrix, ck, cc):
    """Add the sheave cables' forces to f and ck K + cc C to matrix. Returns (energy, power)."""
    sc = model.sheave_cables
    wk = st.elem_work
    xi, xj, e, blk = wk[0:3], wk[3:6], wk[6:9], st.elem_rot[0]
    energy, power = 0.0, 0.0
    for k in range(sc.nodes.shape[0]):
        i, j = sc.nodes[k, 0], sc.nodes[k, 1]
        di, dj = model.dof[i], model.dof[j]
        node_position(model, u, i, xi)
        node_position(model, u, j, xj)
        a = sc.line_axis[k]
        for c in range(3):
            e[c] = xi[c] - sc.sheave[k, c]
        l1 = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        for c in range(3):
            e[c] /= l1
        length = l1 + sum_dot(a, xj, sc.line_origin[k])
        rate = (e[0] * v[di[0]] + e[1] * v[di[1]] + e[2] * v[di[2]]
                + a[0] * v[dj[0]] + a[1] * v[dj[1]] + a[2] * v[dj[2]])
        l0 = sc.rest_length[k]
        stiff = sc.ea[k] / l0
        n_el = stiff * (length - l0)
        ramp = (length - l0) / (l0 * sc.damping_onset[k])
        damp = sc.damping[k] / l0 * min(1.0, max(ramp, 0.0))
        k_rate = sc.damping[k] / l0 * rate / (l0 * sc.damping_onset[k]) if 0.0 < ramp < 1.0 else 0.0
        n = n_el + damp * rate
        st.sheave_force[k] = 0.0
        if length <= l0 or n <= 0.0:
            continue
        st.sheave_force[k] = n
        energy += 0.5 * stiff * (length - l0) ** 2
        power += damp * rate * rate
        for c in range(3):
            f[di[c]] += n * e[c]
            f[dj[c]] += n * a[c]
        if ck == 0.0 and cc == 0.0:
            continue
        kk = ck * (stiff + k_rate) + cc * damp
        # g g^T blocks: (i, i) e e^T, (i, j) e a^T, (j, i) a e^T, (j, j) a a^T; geometric term on (i, i).
        for r in range(3):
            for c in range(3):
                eye = 1.0 if r == c else 0.0
                blk[r, c] = kk * e[r] * e[c] + ck * n / l1 * (eye - e[r] * e[c])
        add_block_dofs(model, matrix, di[0], di[0], blk, 1.0)
        for r in range(3):
            for c in range(3):
                blk[r, c] = kk * e[r] * a[c]
        add_block_dofs(model, matrix, di[0], dj[0], blk, 1.0)
        for r in range(3):
            for c in range(3):
                blk[r, c] = kk * a[r] * e[c]
        add_block_dofs(model, matrix, dj[0], di[0], blk, 1.0)
        for r in range(3):
            for c in range(3):
                blk[r, c] = kk * a[r] * a[c]
        add_block_dofs(model, matrix, dj[0], dj[0], blk, 1.0)
    return energy, power


@njit(cache=True, inline="always")
def sum_dot(a, x, origin):
    """a . (x - origin) for 3-vectors."""
    return a[0] * (x[0] - origin[0]) + a[1] * (x[1] - origin[1]) + a[2] * (x[2] - origin[2])
