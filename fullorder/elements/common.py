"""Shared pieces of the element kernels: node kinematics and adding 3x3 blocks to the band matrix."""

import math

from numba import njit


@njit(cache=True, inline="always")
def node_position(model, u, node, out):
    """Current position (3) of a node: reference + translation dofs."""
    d = model.dof[node]
    for c in range(3):
        out[c] = model.x0[node, c] + u[d[c]]


@njit(cache=True, inline="always")
def add_block(model, matrix, node_a, node_b, blk, sign):
    """matrix[dofs(a), dofs(b)] += sign * blk (3x3), for the free dofs, in band storage."""
    band = model.band
    da, db = model.dof[node_a], model.dof[node_b]
    for r in range(3):
        pr = model.free_index[da[r]]
        if pr < 0:
            continue
        for c in range(3):
            pc = model.free_index[db[c]]
            if pc < 0:
                continue
            matrix[band + pr - pc, pc] += sign * blk[r, c]


@njit(cache=True, inline="always")
def axial_blocks(e, k_axial, n_over_l, c_axial, geo_rate, dv, ck, cc, blk):
    """Tangent block of a two-node axial element, ck K + cc C, into blk (3x3):
    K = k e e^T + (N/l)(I - e e^T) + (c/L0) e [(I - e e^T) dv / l]^T ; C = c_axial e e^T.
    geo_rate: c/(L0 l), the damping term's dependence on the direction."""
    ed = e[0] * dv[0] + e[1] * dv[1] + e[2] * dv[2]
    for r in range(3):
        for c in range(3):
            eye = 1.0 if r == c else 0.0
            ee = e[r] * e[c]
            k = k_axial * ee + n_over_l * (eye - ee) + geo_rate * e[r] * (dv[c] - ed * e[c])
            blk[r, c] = ck * k + cc * c_axial * ee


@njit(cache=True, inline="always")
def norm3(x):
    return math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])


@njit(cache=True, inline="always")
def chord(x0, dof, u, v, i, j, anchor, scratch):
    """Unit chord e (scratch[6:9]) from node i to node j (or to the fixed point `anchor` when j < 0),
    relative velocity dv (scratch[9:12]); returns (length, rate of the length). x0, dof: the model's.

    The helpers that branch take the model's arrays rather than the model: numba increfs and
    decrefs every array of a named tuple that is live across a branch, which cost about 1 us a call."""
    e, dv = scratch[6:9], scratch[9:12]
    for c in range(3):
        xi = x0[i, c] + u[dof[i, c]]
        if j >= 0:
            e[c] = x0[j, c] + u[dof[j, c]] - xi
            dv[c] = v[dof[j, c]] - v[dof[i, c]]
        else:
            e[c] = anchor[c] - xi
            dv[c] = -v[dof[i, c]]
    length = norm3(e)
    for c in range(3):
        e[c] /= length
    return length, e[0] * dv[0] + e[1] * dv[1] + e[2] * dv[2]


@njit(cache=True, inline="always")
def add_axial(dof, free_index, band, f, matrix, i, j, n, e, blk, with_matrix):
    """Scatter a two-node axial element: force n along e (tension positive) and its tangent block
    (+ on the diagonal blocks, - off it); node j < 0 is a fixed anchor. dof, free_index, band: the model's."""
    for c in range(3):
        f[dof[i, c]] -= n * e[c]
        if j >= 0:
            f[dof[j, c]] += n * e[c]
    if not with_matrix:
        return
    for r in range(3):
        pi = free_index[dof[i, r]]
        pj = free_index[dof[j, r]] if j >= 0 else -1
        for c in range(3):
            qi = free_index[dof[i, c]]
            qj = free_index[dof[j, c]] if j >= 0 else -1
            b = blk[r, c]
            if pi >= 0 and qi >= 0:
                matrix[band + pi - qi, qi] += b
            if pj >= 0 and qj >= 0:
                matrix[band + pj - qj, qj] += b
            if pi >= 0 and qj >= 0:
                matrix[band + pi - qj, qj] -= b
            if pj >= 0 and qi >= 0:
                matrix[band + pj - qi, qi] -= b
