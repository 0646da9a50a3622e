"""Penalty contact of nodes with a moving plane, with regularised Coulomb friction.

The plane (state.plane) is a point p, a unit normal n pointing to the free side, and a velocity.
A node is in contact when its penetration d = h0 - (x - p) . n is positive (h0: a stand-off, the
height at which it rests, such as a pendant's wire supports). The normal force along n is
Fn = F_s(d) + lam d dd/dt (Hunt-Crossley damping; clipped at zero, so contact never pulls), with a
penalty spring that starts quadratically over the onset depth d0 and is linear beyond it:
F_s = k d^2 / (2 d0) for d < d0, k (d - d0/2) after. Force and stiffness are then continuous at
touch and at separation, which keeps Newton's iterations from cycling there. Friction opposes the
tangential slip velocity w: F_t = -mu Fn w / sqrt(|w|^2 + v_s^2), Coulomb's law smoothed over the slip
speed v_s. Dissipated power (Fn - F_s) dd/dt + mu Fn |w|^2 / sqrt(|w|^2 + v_s^2).
"""

import math

from numba import njit

from .common import add_block, node_position


@njit(cache=True, inline="always")
def contacts_assemble(model, u, v, plane, f, matrix, ck, cc, force_out, scratch, blk):
    """Add contact forces to f and ck K + cc C to matrix. Returns (stored energy, dissipated power,
    power delivered by the moving plane)."""
    cs = model.contacts
    energy, power, plane_power = 0.0, 0.0, 0.0
    x, w = scratch[0:3], scratch[3:6]
    nx, ny, nz = plane[3], plane[4], plane[5]
    for k in range(cs.nodes.shape[0]):
        node = cs.nodes[k]
        node_position(model, u, node, x)
        d = model.dof[node]
        gap = (x[0] - plane[0]) * nx + (x[1] - plane[1]) * ny + (x[2] - plane[2]) * nz - cs.offset[k]
        force_out[k, 0] = force_out[k, 1] = force_out[k, 2] = 0.0
        if gap >= 0.0:
            continue
        rel0, rel1, rel2 = v[d[0]] - plane[6], v[d[1]] - plane[7], v[d[2]] - plane[8]
        gap_rate = rel0 * nx + rel1 * ny + rel2 * nz
        kn, lam, mu, vs, d0 = cs.stiffness[k], cs.damping[k], cs.friction[k], cs.slip_velocity[k], cs.onset[k]
        pen, pen_rate = -gap, -gap_rate
        if pen < d0:
            fs, ks, es = 0.5 * kn * pen * pen / d0, kn * pen / d0, kn * pen ** 3 / (6.0 * d0)
        else:
            fs, ks, es = kn * (pen - 0.5 * d0), kn, kn * (0.5 * pen * pen - 0.5 * d0 * pen + d0 * d0 / 6.0)
        fn = fs + lam * pen * pen_rate
        energy += es
        if fn <= 0.0:
            power += fs * pen_rate  # the spring's energy is released without force: dissipated
            continue
        w[0], w[1], w[2] = rel0 - gap_rate * nx, rel1 - gap_rate * ny, rel2 - gap_rate * nz
        s = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + vs * vs)
        normal = (nx, ny, nz)
        for c in range(3):
            fc = fn * normal[c] - mu * fn * w[c] / s
            force_out[k, c] = fc
            f[d[c]] -= fc
            plane_power += fc * plane[6 + c]
        power += (fn - fs) * pen_rate + mu * fn * (s * s - vs * vs) / s
        if ck != 0.0 or cc != 0.0:
            # f_int = -(Fn n + F_t), dFn/dx = -ke n^T, dFn/dv = -ce n^T with ke = ks + lam dd/dt, ce = lam d:
            # K = ke n n^T - mu ke w^ n^T ;  C = ce n n^T - mu ce w^ n^T + mu Fn (P/s - w w^T/s^3),
            # w^ = w / s, P = I - n n^T.
            ke, ce = ks + lam * pen_rate, lam * pen
            for r in range(3):
                for c in range(3):
                    nn = normal[r] * normal[c]
                    wn = w[r] / s * normal[c]
                    proj = (1.0 if r == c else 0.0) - nn
                    kk = ke * nn - mu * ke * wn
                    cc_ = ce * nn - mu * ce * wn + mu * fn * (proj / s - w[r] * w[c] / (s * s * s))
                    blk[r, c] = ck * kk + cc * cc_
            add_block(model, matrix, node, node, blk, 1.0)
    return energy, power, plane_power
