"""Nonlinear spring-damper along the line between two nodes, or a node and a fixed anchor.

Tension-positive force F = F_s(delta) + c phi(delta) r sign(rate) |rate|^p + F_f rate / sqrt(rate^2 + v_f^2)
with delta = l - L0, F_s a piecewise-linear table extrapolated linearly, phi(delta) a piecewise-linear
damping shape on the same grid (held beyond it: an orifice whose area follows the stroke, such as a
metering pin or the arresting engine's constant-runout valve), r = 1 when lengthening and r_s when
shortening (check valves, rebound orifices), and F_f a regularised dry friction (seals). Hydraulic
dampers have p = 2.
"""

import math

from numba import njit

from .common import add_axial, axial_blocks, chord


@njit(cache=True, inline="always")
def table_value(xs, fs, n, x):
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
def _shape(xs, ys, n, x):
    """(phi(x), dphi/dx) of a piecewise-linear table held constant beyond its ends."""
    if x <= xs[0]:
        return ys[0], 0.0
    if x >= xs[n - 1]:
        return ys[n - 1], 0.0
    i = 0
    while xs[i + 1] < x:
        i += 1
    slope = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
    return ys[i] + slope * (x - xs[i]), slope


@njit(cache=True, inline="always")
def springs_assemble(model, u, v, f, matrix, ck, cc, force_out, scratch, blk):
    """Add the springs' internal forces to f and ck K + cc C to matrix; returns (energy, power)."""
    sp = model.springs
    x0, dof, free_index, band = model.x0, model.dof, model.free_index, model.band
    energy, power = 0.0, 0.0
    e, dv = scratch[6:9], scratch[9:12]
    for k in range(sp.rest_length.shape[0]):
        i, j = sp.nodes[k, 0], sp.nodes[k, 1]
        length, rate = chord(x0, dof, u, v, i, j, sp.anchor[k], scratch)
        delta = length - sp.rest_length[k]
        n_tab = sp.table_len[k]
        fs, ks, es = table_value(sp.table_x[k], sp.table_f[k], n_tab, delta)
        phi, dphi = _shape(sp.table_x[k], sp.damping_shape[k], n_tab, delta)
        p = sp.exponent[k]
        cd = sp.damping[k] * phi * (sp.shortening_ratio[k] if rate < 0.0 else 1.0)
        mag = abs(rate) ** p
        fd = cd * math.copysign(mag, rate)
        dfd = cd * p * abs(rate) ** (p - 1.0) if (p == 1.0 or rate != 0.0) else 0.0
        vf = sp.friction_velocity[k]
        root = math.sqrt(rate * rate + vf * vf)
        ff = sp.friction[k] * rate / root
        dff = sp.friction[k] * vf * vf / (root * root * root)
        n = fs + fd + ff
        force_out[k] = n
        energy += es
        power += (fd + ff) * rate
        with_matrix = ck != 0.0 or cc != 0.0
        if with_matrix:
            # The damper's direction dependence (rate = e . dv) enters like the bar's: dF/drate / l.
            k_shape = (sp.damping[k] * dphi * (sp.shortening_ratio[k] if rate < 0.0 else 1.0)
                       * math.copysign(mag, rate))
            axial_blocks(e, ks + k_shape, n / length, dfd + dff, (dfd + dff) / length, dv, ck, cc, blk)
        add_axial(dof, free_index, band, f, matrix, i, j, n, e, blk, with_matrix)
    return energy, power
