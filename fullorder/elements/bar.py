"""Corotational two-node bar, optionally tension-only (wire rope, purchase cables), with axial damping.

Axial force N = EA (l - L0)/L0 + c (dl/dt)/L0 s. A tension-only bar carries nothing when slack
(l <= L0) and never pushes (N >= 0); its damper engages over a small strain, s = min(1, strain /
onset), so that the force stays continuous when a slack rope snaps taut (a Kelvin-Voigt damper would
jump there by c (dl/dt)/L0, and Newton's method cannot converge across a jump). Energy: strain
1/2 EA/L0 (l - L0)^2 while it carries load; dissipated power (N - N_elastic) dl/dt, which covers both
the damper and a clamped force.
"""

from numba import njit

from .common import add_axial, axial_blocks, chord


@njit(cache=True, inline="always")
def bars_assemble(model, u, v, rest, f, matrix, ck, cc, force_out, scratch, blk):
    """Add the bars' internal forces to f and ck K + cc C to matrix (if ck or cc != 0), at the rest
    lengths rest (n_bars,) [m] (FEState.bar_rest).

    Returns (strain energy [J], dissipated power [W]). scratch: (12,), blk: (3, 3).
    """
    bars = model.bars
    x0, dof, free_index, band = model.x0, model.dof, model.free_index, model.band
    strain, power = 0.0, 0.0
    e, dv = scratch[6:9], scratch[9:12]
    for k in range(bars.ea.shape[0]):
        i, j = bars.nodes[k, 0], bars.nodes[k, 1]
        length, ldot = chord(x0, dof, u, v, i, j, x0[i], scratch)
        l0 = rest[k]
        stiff = bars.ea[k] / l0
        n_el = stiff * (length - l0)
        damp = bars.damping[k] / l0
        k_rate = 0.0  # d(damping force)/d(length) from the engagement ramp
        if bars.tension_only[k]:
            ramp = (length - l0) / (l0 * bars.damping_onset[k])
            if ramp < 1.0:
                k_rate = damp * ldot / (l0 * bars.damping_onset[k]) if ramp > 0.0 else 0.0
                damp *= max(ramp, 0.0)
        n = n_el + damp * ldot
        active = True
        if bars.tension_only[k]:
            if length <= l0:
                n, n_el, active = 0.0, 0.0, False
            elif n < 0.0:
                n, active = 0.0, False
        force_out[k] = n
        if n_el != 0.0 or active:
            strain += 0.5 * stiff * (length - l0) ** 2
        power += (n - n_el) * ldot
        if n == 0.0 and not active:
            continue
        with_matrix = ck != 0.0 or cc != 0.0
        if with_matrix:
            axial_blocks(e, stiff + k_rate, n / length, damp, damp / length, dv, ck, cc, blk)
        add_axial(dof, free_index, band, f, matrix, i, j, n, e, blk, with_matrix)
    return strain, power
