"""Nonlinear spring-damper along the line between two nodes, or a node and a fixed anchor.

Tension-positive force F = F_s(delta) + sign(rate) c |rate|^p, delta = l - L0, F_s a piecewise-linear
table extrapolated linearly (hydraulic dampers with p = 2, oleo struts, hold-down dampers).
"""

import math

from numba import njit

from .common import add_axial, axial_blocks, chord


@njit(cache=True, inline="always")
def _table(xs, fs, n, x):
    """(F(x), dF/dx, integral of F from 0 to x) of a piecewise-linear table, linear beyond its ends."""
    i = 0
    while i < n - 2 and xs[i + 1] < x:
        i += 1
    slope = (fs[i + 1] - fs[i]) / (xs[i + 1] - xs[i])
    value = fs[i] + slope * (x - xs[i])
    # Integral by the trapezoid rule over the table's pieces between 0 and x.
    lo, hi, sign = (0.0, x, 1.0) if x >= 0.0 else (x, 0.0, -1.0)
    area = 0.0
    for m in range(n - 1):
        a = xs[m] if m > 0 else -1e300
        b = xs[m + 1] if m < n - 2 else 1e300
        a, b = max(a, lo), min(b, hi)
        if b > a:
            s = (fs[m + 1] - fs[m]) / (xs[m + 1] - xs[m])
            fa, fb = fs[m] + s * (a - xs[m]), fs[m] + s * (b - xs[m])
            area += 0.5 * (fa + fb) * (b - a)
    return value, slope, sign * area


@njit(cache=True, inline="always")
def springs_assemble(model, u, v, f, matrix, ck, cc, force_out, scratch, blk):
    """Add the springs' internal forces to f and ck K + cc C to matrix; returns (energy, power)."""
    sp = model.springs
    energy, power = 0.0, 0.0
    e, dv = scratch[6:9], scratch[9:12]
    for k in range(sp.rest_length.shape[0]):
        i, j = sp.nodes[k, 0], sp.nodes[k, 1]
        length, rate = chord(model, u, v, i, j, sp.anchor[k], scratch)
        fs, ks, es = _table(sp.table_x[k], sp.table_f[k], sp.table_len[k], length - sp.rest_length[k])
        p, cd = sp.exponent[k], sp.damping[k]
        fd = cd * math.copysign(abs(rate) ** p, rate)
        dfd = cd * p * abs(rate) ** (p - 1.0) if (p == 1.0 or rate != 0.0) else 0.0
        n = fs + fd
        force_out[k] = n
        energy += es
        power += fd * rate
        with_matrix = ck != 0.0 or cc != 0.0
        if with_matrix:
            # The damper's direction dependence (rate = e . dv) enters like the bar's: dfd/drate / l.
            axial_blocks(e, ks, n / length, dfd, dfd / length, dv, ck, cc, blk)
        add_axial(model, f, matrix, i, j, n, e, blk, with_matrix)
    return energy, power
