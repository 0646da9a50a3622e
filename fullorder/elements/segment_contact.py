"""Penalty contact between a node and a cable segment (the hook throat on the deck pendant).

The segment is the line between two nodes a, b (a bar of the cable); the contact radius R is the
cable's radius plus the throat's. With c the closest point of the segment to the node p (parameter s
in [0, 1]) and d = |p - c|, the pair is active when d < R; the normal force along n = (p - c)/d is
F_s(R - d) + lam (R - d) d(R - d)/dt (the plane contact's law: quadratic onset, Hunt-Crossley
damping), and regularised Coulomb friction opposes the node's slip relative to the cable at c, so
the cable slides through the throat. The reaction goes to a and b in the ratio (1 - s) : s.
The 9 x 9 tangent is a central difference of the pair's force (only active pairs pay for it).

Pairs come in groups (one node against the segments of one cable); in each group only the pair
closest to the node acts, so the node crossing from one segment to the next feels one contact. A
capturing group (the hook's throat against a pendant) turns into a ring when the node first touches
its cable: from then on the force holds the node within R of the cable (the same law with the
penetration d - R, pulling). state.segment_capture_t holds the capture time of each group (-1 before).

The cable slides through a ring as rope, not as nodes: a node reaching the ring would sit in the
cable's kink, clear of both its segments, and the ring would let go of it (the load falls to zero,
then comes back as a spike), and a ring that holds the kink holds the rope far beyond its friction.
So after each step (update_slides) the rope moves from one side of the ring to the other by its rest
lengths: each side's bars (those of the group's cable beyond the ring's segment) are scaled by one
factor, so that the sides' mean tensions T = EA (l - L)/L (l, L: the side's length and rest length)
keep to the capstan law T_high <= T_low exp(mu theta), mu the pair's friction and theta the rope's
turn at the ring (between the directions from the node to the cable two segments away on either
side). The nodes stay where they are; the strain energy the move releases is friction's, added to the
dissipated energy.
"""

import math

from numba import njit

from .common import node_position

_FD_STEP_M = 1e-7
_FD_STEP_MPS = 1e-7


@njit(cache=True, inline="always")
def _closest(pos):
    """(segment parameter s, offset of the node from it (3), distance) of the node's closest point
    on the segment."""
    ex, ey, ez = pos[6] - pos[3], pos[7] - pos[4], pos[8] - pos[5]
    length2 = ex * ex + ey * ey + ez * ez
    s = ((pos[0] - pos[3]) * ex + (pos[1] - pos[4]) * ey + (pos[2] - pos[5]) * ez) / length2
    s = min(1.0, max(0.0, s))
    dx = pos[0] - (pos[3] + s * ex)
    dy = pos[1] - (pos[4] + s * ey)
    dz = pos[2] - (pos[5] + s * ez)
    return s, dx, dy, dz, math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, inline="always")
def _pair_force(pos, vel, mode, radius, kn, lam, mu, vs, d0, out):
    """Force on the node (out[0:3]) and the segment parameter s of a pair from the stacked positions
    and velocities (node, a, b); mode 1: contact pushes the node out, -1: a ring holds it in.
    Returns (active, s, stored energy, dissipated power)."""
    s, dx, dy, dz, dist = _closest(pos)
    out[0] = out[1] = out[2] = 0.0
    pen = mode * (radius - dist)
    if pen <= 0.0 or dist == 0.0:
        return False, s, 0.0, 0.0
    nx, ny, nz = mode * dx / dist, mode * dy / dist, mode * dz / dist
    # Relative velocity of the node against the cable's material point at c.
    rv0 = vel[0] - ((1.0 - s) * vel[3] + s * vel[6])
    rv1 = vel[1] - ((1.0 - s) * vel[4] + s * vel[7])
    rv2 = vel[2] - ((1.0 - s) * vel[5] + s * vel[8])
    pen_rate = -(rv0 * nx + rv1 * ny + rv2 * nz)
    if pen < d0:
        fs, es = 0.5 * kn * pen * pen / d0, kn * pen ** 3 / (6.0 * d0)
    else:
        fs, es = kn * (pen - 0.5 * d0), kn * (0.5 * pen * pen - 0.5 * d0 * pen + d0 * d0 / 6.0)
    fn = fs + lam * pen * pen_rate
    if fn <= 0.0:
        return True, s, es, fs * pen_rate
    w0, w1, w2 = rv0 + pen_rate * nx, rv1 + pen_rate * ny, rv2 + pen_rate * nz  # tangential slip
    sl = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2 + vs * vs)
    out[0] = fn * nx - mu * fn * w0 / sl
    out[1] = fn * ny - mu * fn * w1 / sl
    out[2] = fn * nz - mu * fn * w2 / sl
    power = (fn - fs) * pen_rate + mu * fn * (sl * sl - vs * vs) / sl
    return True, s, es, power


@njit(cache=True, inline="always")
def _gather(model, u, v, pair_nodes, pos, vel):
    for m in range(3):
        node = pair_nodes[m]
        d = model.dof[node]
        for c in range(3):
            pos[3 * m + c] = model.x0[node, c] + u[d[c]]
            vel[3 * m + c] = v[d[c]]


@njit(cache=True, inline="always")
def _scatter_force(model, f, pair_nodes, force, s):
    """Internal force of the pair: the node is pushed by +force, a and b by -(1 - s) and -s of it."""
    weights = (1.0, -(1.0 - s), -s)
    for m in range(3):
        d = model.dof[pair_nodes[m]]
        for c in range(3):
            f[d[c]] -= weights[m] * force[c]


@njit(cache=True, inline="always")
def _nearest_pair(model, u, v, g, pos, vel):
    """Index of the group's pair closest to its node (positions and velocities left in pos, vel)."""
    sc = model.segment_contacts
    best, best_d = -1, math.inf
    for k in range(sc.group_start[g], sc.group_start[g + 1]):
        _gather(model, u, v, sc.nodes[k], pos, vel)
        d = _closest(pos)[4] - sc.radius[k]
        if d < best_d:
            best, best_d = k, d
    _gather(model, u, v, sc.nodes[best], pos, vel)
    return best


@njit(cache=True)
def segment_contacts_assemble(model, st, u, v, f, matrix, ck, cc):
    """Add node-segment contact forces to f and ck K + cc C to matrix (central differences), the
    closest pair of each group. Returns (stored energy, dissipated power)."""
    sc = model.segment_contacts
    force_out, work = st.segment_force, st.pair_work
    energy, power = 0.0, 0.0
    pos, vel, frc, fp, fm = work[0:9], work[9:18], work[18:21], work[21:24], work[24:27]
    band = model.band
    force_out[:] = 0.0
    for g in range(sc.group_start.shape[0] - 1):
        if sc.group_start[g + 1] == sc.group_start[g]:
            continue
        k = _nearest_pair(model, u, v, g, pos, vel)
        pair = sc.nodes[k]
        mode = -1.0 if st.segment_capture_t[g] >= 0.0 else 1.0
        args = (sc.radius[k], sc.stiffness[k], sc.damping[k], sc.friction[k], sc.slip_velocity[k], sc.onset[k])
        active, s, es, pw = _pair_force(pos, vel, mode, args[0], args[1], args[2], args[3], args[4], args[5], frc)
        force_out[k, 0], force_out[k, 1], force_out[k, 2] = frc[0], frc[1], frc[2]
        if not active:
            continue
        energy += es
        power += pw
        _scatter_force(model, f, pair, frc, s)
        if ck == 0.0 and cc == 0.0:
            continue
        # Column j of the 9 x 9 tangent of the pair's internal force, by central differences in the
        # stacked position (K) and velocity (C) of (node, a, b).
        for j in range(9):
            coefs = (ck, cc)
            for kind in range(2):
                if coefs[kind] == 0.0:
                    continue
                arr = pos if kind == 0 else vel
                h = _FD_STEP_M if kind == 0 else _FD_STEP_MPS
                keep = arr[j]
                arr[j] = keep + h
                _, sp, _, _ = _pair_force(pos, vel, mode, args[0], args[1], args[2], args[3], args[4], args[5], fp)
                arr[j] = keep - h
                _, sm, _, _ = _pair_force(pos, vel, mode, args[0], args[1], args[2], args[3], args[4], args[5], fm)
                arr[j] = keep
                pc = model.free_index[model.dof[pair[j // 3], j % 3]]
                if pc < 0:
                    continue
                for m in range(3):
                    wp = (1.0, -(1.0 - sp), -sp)[m]
                    wm = (1.0, -(1.0 - sm), -sm)[m]
                    d = model.dof[pair[m]]
                    for c in range(3):
                        pr = model.free_index[d[c]]
                        if pr < 0 or abs(pr - pc) > band:
                            continue
                        deriv = -(wp * fp[c] - wm * fm[c]) / (2.0 * h)
                        matrix[band + pr - pc, pc] += coefs[kind] * deriv
    return energy, power


@njit(cache=True)
def update_captures(model, st, t):
    """After a converged step: a capturing group whose node touches its cable is captured at t."""
    sc = model.segment_contacts
    pos, vel = st.pair_work[0:9], st.pair_work[9:18]
    for g in range(sc.group_start.shape[0] - 1):
        if not sc.group_capture[g] or st.segment_capture_t[g] >= 0.0:
            continue
        if sc.group_start[g + 1] == sc.group_start[g]:
            continue
        k = _nearest_pair(model, st.u, st.v, g, pos, vel)
        if _closest(pos)[4] < sc.radius[k]:
            st.segment_capture_t[g] = t


SLIDE_MAX_FRACTION = 1e-3  # the most rope a slide moves in one step, as a fraction of the shorter side


@njit(cache=True, inline="always")
def capstan_ratio(friction, cos_between):
    """exp(mu theta): the most one side's tension may exceed the other's before the rope slips, theta
    the rope's turn round the ring (pi less the angle between its two sides, cos_between its cosine)."""
    return math.exp(friction * (math.pi - math.acos(min(1.0, max(-1.0, cos_between)))))


@njit(cache=True, inline="always")
def capstan_move(t_a, t_b, ratio, k_a, k_b):
    """Rope [m] to move into side a (negative: into b) so that the sides' tensions (over a common
    stiffness) t_a, t_b, each falling by k per metre of rope it takes in, come back within ratio of
    each other; 0 where they are within it."""
    if t_a > ratio * t_b:
        return (t_a - ratio * t_b) / (k_a + ratio * k_b)
    if t_b > ratio * t_a:
        return -(t_b - ratio * t_a) / (k_b + ratio * k_a)
    return 0.0


@njit(cache=True, inline="always")
def _bar_length(model, st, k, pos):
    """Current length [m] of bar k."""
    xa, xb = pos[0:3], pos[3:6]
    node_position(model, st.u, model.bars.nodes[k, 0], xa)
    node_position(model, st.u, model.bars.nodes[k, 1], xb)
    return math.sqrt((xb[0] - xa[0]) ** 2 + (xb[1] - xa[1]) ** 2 + (xb[2] - xa[2]) ** 2)


@njit(cache=True, inline="always")
def _side(model, st, sc, first, stop, pos):
    """Rest length and length [m] of the bars of pairs first:stop of a captured cable."""
    rest, length = 0.0, 0.0
    for p in range(first, stop):
        rest += st.bar_rest[sc.bar[p]]
        length += _bar_length(model, st, sc.bar[p], pos)
    return rest, length


@njit(cache=True, inline="always")
def _scale_side(model, st, sc, first, stop, factor, pos):
    """Scale the rest lengths of the bars of pairs first:stop by factor; returns the strain energy
    it releases [J]."""
    released = 0.0
    for p in range(first, stop):
        k = sc.bar[p]
        length = _bar_length(model, st, k, pos)
        r0 = st.bar_rest[k]
        r1 = r0 * factor
        stiff = model.bars.ea[k]
        e0 = 0.5 * stiff / r0 * (length - r0) ** 2 if length > r0 else 0.0
        e1 = 0.5 * stiff / r1 * (length - r1) ** 2 if length > r1 else 0.0
        released += e0 - e1
        st.bar_rest[k] = r1
    return released


@njit(cache=True, inline="always")
def _unit_to(model, st, node, other, pos, out):
    """Unit vector (out, 3) from node to other at the current positions."""
    xa, xb = pos[0:3], pos[3:6]
    node_position(model, st.u, node, xa)
    node_position(model, st.u, other, xb)
    n = 0.0
    for c in range(3):
        out[c] = xb[c] - xa[c]
        n += out[c] * out[c]
    n = math.sqrt(n)
    for c in range(3):
        out[c] /= n


@njit(cache=True)
def update_slides(model, st):
    """After a converged step (and update_captures): each captured cable with all its bars slides
    through its ring by the capstan law (module docstring). Returns the strain energy released [J] (the
    friction's work; the caller moves it from the stored to the dissipated energy)."""
    sc = model.segment_contacts
    pos, vel = st.pair_work[0:9], st.pair_work[9:18]
    work = st.pair_work[27:48]
    released = 0.0
    for g in range(sc.group_start.shape[0] - 1):
        start, stop = sc.group_start[g], sc.group_start[g + 1]
        if stop - start < 3 or st.segment_capture_t[g] < 0.0:
            continue
        whole = True
        for p in range(start, stop):
            whole = whole and sc.bar[p] >= 0
        if not whole:  # no bars given, or (a sampled mesh) not all of them
            continue
        k = _nearest_pair(model, st.u, st.v, g, pos, vel)
        if k == start or k == stop - 1:
            continue
        l_a, len_a = _side(model, st, sc, start, k, work)
        l_b, len_b = _side(model, st, sc, k + 1, stop, work)
        e_a, e_b = len_a - l_a, len_b - l_b
        if e_a + e_b <= 0.0:  # slack both sides: nothing to pull the rope through
            continue
        node = sc.nodes[k, 0]
        u_a, u_b = work[6:9], work[9:12]
        _unit_to(model, st, node, sc.nodes[max(k - 2, start), 1], work, u_a)
        _unit_to(model, st, node, sc.nodes[min(k + 2, stop - 1), 2], work, u_b)
        cap = capstan_ratio(sc.friction[k], u_a[0] * u_b[0] + u_a[1] * u_b[1] + u_a[2] * u_b[2])
        # The sides' mean strains (tensions over EA), each falling by 1/L per metre of rope taken in.
        move = capstan_move(e_a / l_a, e_b / l_b, cap, 1.0 / l_a, 1.0 / l_b)
        if move == 0.0:
            continue
        most = SLIDE_MAX_FRACTION * min(l_a, l_b)
        move = min(most, max(-most, move))
        released += _scale_side(model, st, sc, start, k, (l_a + move) / l_a, work)
        released += _scale_side(model, st, sc, k + 1, stop, (l_b - move) / l_b, work)
    return released
