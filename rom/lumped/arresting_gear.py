"""A lumped reduction of the full-order arresting gear (fullorder/components/arresting_gear.py):
the same engine, dampers and cables, each purchase cable on the full-order model's nodes, moving
along the cable only, the pendant's sides as taut strings, driven by the hook throat's path; no
fitted parameter.

Per side s (port, starboard), along the cable from the throat to the engine:
  throat -[pendant side and sheave cable, tension-only spring k1, dashpot c1]- node 0
         -[sheave damper]- node 1 -[purchase-cable bars, tension-only]- ... node n-1
         -[anchor damper]- crosshead,
the n = segments + 1 nodes and their bars those of the full-order below-deck line (its taut 1.5 m
dead end into the crosshead taken as rigid), node 0 also carrying the terminal and the pendant side
(the rope moves along itself at node 0's speed; without it the early pull was 5-15 % low against
the full-order one), the crosshead shared by both sides (its coordinate the
payout per cable, as in the full-order model), against the engine F = F_acc(p) + c(p) (dp/dt)^2
(engine_table) and its battery stop at p = 0. The dampers are the full-order tables (damper_table)
with quadratic damping, slower while they return.

Each side pays out its rope's length from the throat to its deck sheave less its share of the
pendant, which starts as that distance at engagement (lumped_engage: the wire caught, at the
throat's place then) and changes as the pendant slides through the throat: frictionless up to the
capstan law, the sides' pendant tensions kept within exp(mu theta) of each other (mu the throat's
friction, theta the rope's turn at the throat), the full-order throat's law
(fullorder/elements/segment_contact.py update_slides).

The rope from a sheave to the throat is the chord between them plus the side's transverse sine
modes (pendant_modes_step): axially quasi-static (its longitudinal waves cross it in 10 ms), but
transversely a taut string whose kinks cross it at sqrt(T / rho), 150-300 m/s, in 0.1-0.2 s, the
scale of the 10 Hz loads. Caught at rest by a throat at 60 m/s, the rope trails behind the chord
(pendant_modes_kick) and rings at about 5 Hz; its modes lengthen the side (pendant_shape: more
stretch) and turn its pull at the throat toward the trailing rope. Eight modes cannot hold the
kink in the first milliseconds, when it is shorter than their half wavelengths (L / 8, 2 m): for
that long each side pulls the throat as a string at rest struck at the throat's speed across it
(smith_impact, Smith's solution; at 51 m/s its tension is 140 kN and the pull of both sides 90 kN
from the first millisecond, where the modes' ramps up over 10 ms), handing over to the modes as the
kink runs L / 8 (_pickup, about 13 ms). The wire supports hold the rope up off the deck
(pendant_supports: the full-order pendant's per-node supports as a stiffness per length): as the
throat comes back down after its upswing the rope's waves would otherwise swing on below the deck,
into it, and pull the throat down where the full-order rope, lying on its supports, pulls it up.
One model serves every wire of a carrier (they share the configuration). Explicit symplectic Euler
at SUBSTEP_S for the cables and the crosshead (on the held-out landings' throat paths the 10 Hz
hook load is the same from 1e-4 to
5e-4 s), once a step for the modes; the tensions reported are their means over the frame (a
tension-only contact resolved at the substep makes the last substep's value a biased sample).

Frame: the landing-area frame (x along the landing axis, y to starboard, z down).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fullorder.components.arresting_gear import damper_table, engine_table, purchase_line_m
from fullorder.elements.segment_contact import capstan_move, capstan_ratio

SUBSTEP_S = 5.0e-4
PENDANT_MODES = 8    # transverse sine modes per pendant side (the 10 Hz hook load within 0.1 % of 12 modes')
MIN_WAVE_TENSION_N = 1.0e3  # a slack side's modes keep this much tension (a finite wave speed)
SUPPORT_POINTS = 4 * PENDANT_MODES  # places along a side where the wire supports hold its rope up


class LumpedArrestingGear(NamedTuple):
    """Frozen: the lumped arresting gear of any wire (the wire's place comes at engagement)."""
    half_span_m: float         # l0: the deck sheaves at y = -l0 (port), +l0 (starboard) [m]
    sheave_z_m: float          # the sheaves' and the pendant's height, frame z (negative: above the deck)
    k1: float                  # N/m, pendant side with the sheave cable
    c1: float                  # N s/m
    bar_k: np.ndarray          # (n - 2,) N/m, the purchase-cable bars from node 1 to node n-1
    bar_c: np.ndarray          # (n - 2,) N s/m
    mass: np.ndarray           # (n,) kg, the nodes (each side)
    crosshead_kg: float
    damper_x: np.ndarray       # (2, 4) m: sheave, anchor damper tables from zero elongation
    damper_f: np.ndarray       # (2, 4) N
    damper_c: np.ndarray       # (2,) N s^2/m^2
    damper_return: np.ndarray  # (2,) damping multiplier while returning
    stop_stiffness: float      # N/m beyond a damper's stroke
    engine_p: np.ndarray       # (n,) m payout
    engine_f: np.ndarray       # (n,) N
    engine_c: np.ndarray       # (n,) N s^2/m^2
    substep_s: float
    line_rest_m: np.ndarray    # (n,) m: each node's place along the unfolded below-deck line (purchase_line_m)
    throat_friction: float     # mu of the pendant in the throat (hook.toml contact.cable_friction)
    pendant_kg_m: float        # the pendant's linear density [kg/m], for its transverse waves
    pendant_ea_N: float        # the pendant's axial stiffness EA [N]
    support_N_m2: float        # the wire supports' stiffness under the pendant [N/m per m of rope]
    support_sines: np.ndarray  # (SUPPORT_POINTS, PENDANT_MODES) the modes' shapes at pendant_supports' places


class LumpedArrestState(NamedTuple):
    """Mutable, preallocated."""
    u: np.ndarray          # (2, n) m: the nodes' displacement toward the deck, per side
    v: np.ndarray          # (2, n) m/s
    crosshead: np.ndarray  # (2,) payout [m], rate [m/s]
    wire_x: np.ndarray     # (1,) m: the wire caught; nan before engagement
    rest: np.ndarray       # (2,) m: each side's share of the pendant, throat to sheave (its length at engagement, then slid)
    tension: np.ndarray    # (2,) N: each side's pendant tension at the throat, mean over the last step
    purchase: np.ndarray   # (2,) N: each side's purchase-cable tension below the sheave damper, mean over the last step
    engine_N: np.ndarray   # (1,) N: the engine's force on the crosshead
    modes: np.ndarray      # (2, PENDANT_MODES, 3) m: each side's transverse sine-mode amplitudes, off its chord
    mode_rates: np.ndarray  # (2, PENDANT_MODES, 3) m/s
    throat_vel: np.ndarray  # (3,) m/s: the throat's velocity in the last step (the modes take its changes)
    work: np.ndarray       # (2, 10) per side: payout demand [m], its rate [m/s], the rope's direction from the
                           # throat (3), the chord's unit vector sheave -> throat (3), its length [m] and rate [m/s]
    engaged_s: np.ndarray  # (1,) s since engagement
    pickup: np.ndarray     # (2,) each side's weight of the struck string's pull (smith_impact), 1 at the catch, then 0


CROSSHEAD_GAP_M = 2.0  # the anchor damper's 0.5 m and the 1.5 m dead end, from node n-1 to the crosshead


def lumped_arresting_gear(gear: dict, throat_friction: float, substep_s: float = SUBSTEP_S) -> LumpedArrestingGear:
    """The lumped gear from an arresting_gear.toml configuration and the hook throat's friction
    coefficient on the pendant (hook.toml contact.cable_friction)."""
    if not throat_friction >= 0.0:
        raise ValueError(f"throat_friction must be a coefficient >= 0, not {throat_friction}")
    p, pc, e = gear["pendant"], gear["purchase_cable"], gear["engine"]
    l0, z = 0.5 * p["sheave_span_m"], -p["height_m"]
    seg = pc["below_deck_length_m"] / pc["segments"]
    rho = pc["linear_density_kg_m"]
    rest = purchase_line_m(gear)
    bars = np.diff(rest[1:])
    side = l0 - p["terminal_gap_m"]                    # pendant from the centreline to a terminal
    k1 = 1.0 / (side / p["axial_stiffness_N"] + p["terminal_gap_m"] / pc["axial_stiffness_N"])
    ea_l = pc["axial_stiffness_N"] / seg
    xs, fs, cs, rs = [], [], [], []
    for d in (gear["sheave_damper"], gear["anchor_damper"]):
        x_t, f_t = damper_table(d, ea_l)
        xs.append(x_t[1:])
        fs.append(f_t[1:])
        cs.append(d["damping_N_s2_m2"])
        rs.append(d["return_ratio"])
    grid, force, c = engine_table(gear)
    # The nodes carry the full-order gear's whole mass. Node 0 has a quarter segment, the terminal
    # and the pendant side: axially quasi-static, the side moves along its rope at node 0's speed
    # (the rope fed in over the sheave), so all of its mass is node 0's to accelerate. The dead end's
    # is split between node n-1 and the crosshead.
    dead_end_kg = 1.5 * 1.5 * rho  # each side's 1.5 m dead-end rope into the crosshead, 1.5 times as dense
    mass = np.zeros(bars.size + 2)
    mass[0] = 0.25 * seg * rho + p["terminal_mass_kg"] + p["linear_density_kg_m"] * side
    mass[1:-1] += 0.5 * rho * bars
    mass[2:] += 0.5 * rho * bars
    mass[-1] += 0.5 * dead_end_kg
    crosshead_kg = e["effective_mass_kg"] + 2.0 * 0.5 * dead_end_kg
    return LumpedArrestingGear(
        float(l0), float(z), k1,
        p["axial_damping_N_s"] / side, pc["axial_stiffness_N"] / bars, pc["axial_damping_N_s"] / bars, mass,
        crosshead_kg, np.array(xs, float), np.array(fs, float),
        np.array(cs, float), np.array(rs, float), ea_l, grid[1:].copy(), force[1:].copy(), c[1:].copy(),
        float(substep_s), rest, float(throat_friction), float(p["linear_density_kg_m"]), float(p["axial_stiffness_N"]),
        p["support_stiffness_N_m"] / p["fine_element_m"],
        np.sin(np.outer((np.arange(SUPPORT_POINTS) + 0.5) / SUPPORT_POINTS, np.arange(1, PENDANT_MODES + 1) * np.pi)))


def new_lumped_state(m: LumpedArrestingGear) -> LumpedArrestState:
    n = m.mass.shape[0]
    return LumpedArrestState(np.zeros((2, n)), np.zeros((2, n)), np.zeros(2), np.full(1, np.nan), np.zeros(2),
                             np.zeros(2), np.zeros(2), np.zeros(1), np.zeros((2, PENDANT_MODES, 3)),
                             np.zeros((2, PENDANT_MODES, 3)), np.zeros(3), np.zeros((2, 10)), np.zeros(1), np.zeros(2))


def line_width(m: LumpedArrestingGear) -> int:
    """The length of a lumped_line row."""
    return 2 * m.mass.shape[0] + 2


@njit(cache=True, inline="always")
def lumped_line(st, out):
    """The cables' state for drawing into out (line_width): the wire caught [m from the ramp; nan
    before engagement], the crosshead's payout [m], then each side's node displacements toward the
    deck [m] (port, starboard)."""
    n = st.u.shape[1]
    out[0], out[1] = st.wire_x[0], st.crosshead[0]
    for s in range(2):
        for k in range(n):
            out[2 + s * n + k] = st.u[s, k]


@njit(cache=True, inline="always")
def _to_sheave(wire_x_m, half_span_m, sheave_z_m, s, throat):
    """Throat minus side s's deck sheave (frame) [m], the wire at wire_x_m [m]."""
    return throat[0] - wire_x_m, throat[1] - (2 * s - 1) * half_span_m, throat[2] - sheave_z_m


@njit(cache=True, error_model="numpy")
def lumped_engage(m, st, wire_x_m, throat):
    """The wire at wire_x_m [m] caught with the throat at throat (3,) [m]: from here each side pays
    out its length beyond this one."""
    st.wire_x[0] = wire_x_m
    for s in range(2):
        d0, d1, d2 = _to_sheave(wire_x_m, m.half_span_m, m.sheave_z_m, s, throat)
        st.rest[s] = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    st.modes[:] = 0.0  # the pendant straight and at rest: the throat's velocity comes as a change at the first step
    st.mode_rates[:] = 0.0
    st.throat_vel[:] = 0.0
    st.engaged_s[0] = 0.0
    st.pickup[:] = 1.0


@njit(cache=True, inline="always")
def _damper(x, f, damping, return_ratio, stop_stiffness, k, e, rate):
    """Force [N] of damper k (0 sheave, 1 anchor) at elongation e [m] and its rate [m/s]; x, f,
    damping, return_ratio: LumpedArrestingGear.damper_x, damper_f, damper_c, damper_return."""
    if e <= 0.0:
        return 0.0
    if e >= x[k, 3]:
        fs = f[k, 3] + (e - x[k, 3]) * stop_stiffness
    else:
        i = 0
        while e > x[k, i + 1]:
            i += 1
        fs = f[k, i] + (f[k, i + 1] - f[k, i]) * (e - x[k, i]) / (x[k, i + 1] - x[k, i])
    c = damping[k] * (return_ratio[k] if rate < 0.0 else 1.0)
    return max(0.0, fs + c * rate * abs(rate))


@njit(cache=True, inline="always")
def _engine(xs, fs, cs, p, rate):
    """The engine's force [N] on the crosshead at payout p [m] and its rate (xs, fs, cs:
    LumpedArrestingGear.engine_p, engine_f, engine_c)."""
    if p <= 0.0:
        return 0.0
    n = xs.shape[0]
    if p >= xs[n - 1]:
        i, w = n - 2, 1.0
    else:
        lo, hi = 0, n - 1  # bisection: xs[lo] <= p < xs[hi]
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if xs[mid] <= p:
                lo = mid
            else:
                hi = mid
        i, w = lo, (p - xs[lo]) / (xs[lo + 1] - xs[lo])
    f = fs[i] + w * (fs[i + 1] - fs[i])
    c = cs[i] + w * (cs[i + 1] - cs[i])
    return f + c * rate * abs(rate)


@njit(cache=True, inline="always")
def pendant_modes_kick(a_rates, throat_vel, last_vel):
    """The throat's velocity changed from last_vel to throat_vel (3,) [m/s], the rope not following
    at once: the modes' rates a_rates (M, 3) take minus the change's sine series along the chord
    (sigma from the sheave, 0, to the throat, 1: sum_m 2 (-1)^(m+1) / (m pi) sin(m pi sigma) = sigma)."""
    for k in range(a_rates.shape[0]):
        c = 2.0 * (1.0 if k % 2 == 0 else -1.0) / ((k + 1) * math.pi)
        for i in range(3):
            a_rates[k, i] -= c * (throat_vel[i] - last_vel[i])


@njit(cache=True, inline="always")
def pendant_modes_step(a, a_rates, chord, length_m, length_rate, tension_N, kg_m, h):
    """Advance one side's transverse modes a, a_rates (M, 3) [m, m/s] by h [s] (symplectic Euler):
    a taut string of tension tension_N between its fixed sheave and the throat, chord (3,) its unit
    vector, length_m [m] growing at length_rate [m/s]; the rope fed in over the sheave comes in
    without the modes' motion, so a growing span slows them by length_rate / length. The modes stay
    off the chord (the chord's own direction is the axial, quasi-static motion)."""
    c2 = max(tension_N, MIN_WAVE_TENSION_N) / kg_m / (length_m * length_m)
    feed = max(length_rate, 0.0) / length_m
    for k in range(a.shape[0]):
        om2 = c2 * ((k + 1) * math.pi) ** 2
        for i in range(3):
            a_rates[k, i] -= h * (om2 * a[k, i] + feed * a_rates[k, i])
            a[k, i] += h * a_rates[k, i]
        pa, pb = 0.0, 0.0
        for i in range(3):
            pa += a[k, i] * chord[i]
            pb += a_rates[k, i] * chord[i]
        for i in range(3):
            a[k, i] -= pa * chord[i]
            a_rates[k, i] -= pb * chord[i]


@njit(cache=True, inline="always")
def pendant_supports(a, a_rates, rest_z_m, throat_z_m, support_N_m2, kg_m, sines, h):
    """The wire supports under one side over h [s]: where its rope (the chord from its sheave at the
    rest height rest_z_m to the throat at throat_z_m, frame z down [m], and the modes a (M, 3) [m]) is
    below the rest height, they push it up by support_N_m2 [N/m per m of rope] of the depth, into the
    modes' rates a_rates (sampled at the places of sines (P, M): the modes' shapes there, the side cut
    in P equal parts; the full-order pendant's per-node supports as a stiffness per length)."""
    points, m_count = sines.shape
    for j in range(points):
        depth = (throat_z_m - rest_z_m) * (j + 0.5) / points
        for k in range(m_count):
            depth += a[k, 2] * sines[j, k]
        if depth > 0.0:
            # Mode k's share of a load per length f: 2 / (rho L) times its integral against its shape.
            kick = -2.0 * h * support_N_m2 * depth / (kg_m * points)
            for k in range(m_count):
                a_rates[k, 2] += kick * sines[j, k]


@njit(cache=True, inline="always")
def pendant_shape(a, a_rates, chord, length_m, out):
    """One side's shape from its modes: out (5,) = the rope's length beyond the chord [m]
    (sum |a_m|^2 (m pi)^2 / 4L), its rate [m/s], and the rope's unit direction at the throat,
    pointing away from it along the rope (minus the chord's, turned by the modes' slope there)."""
    extra, extra_rate = 0.0, 0.0
    t0, t1, t2 = chord[0], chord[1], chord[2]
    for k in range(a.shape[0]):
        q = (k + 1) * math.pi
        sign = 1.0 if k % 2 == 1 else -1.0  # cos(m pi), m = k + 1
        aa, ab = 0.0, 0.0
        for i in range(3):
            aa += a[k, i] * a[k, i]
            ab += a[k, i] * a_rates[k, i]
        extra += aa * q * q / (4.0 * length_m)
        extra_rate += ab * q * q / (2.0 * length_m)
        t0 += a[k, 0] * q * sign / length_m
        t1 += a[k, 1] * q * sign / length_m
        t2 += a[k, 2] * q * sign / length_m
    tn = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    out[0], out[1] = extra, extra_rate
    out[2], out[3], out[4] = -t0 / tn, -t1 / tn, -t2 / tn


@njit(cache=True, inline="always")
def smith_impact(speed_m_s, ea_N, kg_m):
    """A string at rest, axial stiffness ea_N [N] and density kg_m [kg/m], struck transversely at
    speed_m_s [m/s] (Smith's solution, exact until waves come back from its ends): the strain e with
    V = c sqrt(e (2 sqrt(e (1 + e)) - e)), c = sqrt(EA / rho). Returns its tension [N] (EA e), the sine
    of the rope's angle at the striker from the string's line, and the kink's speed along it
    c (sqrt(e (1 + e)) - e) [m/s]."""
    c = math.sqrt(ea_N / kg_m)
    v2 = (speed_m_s / c) ** 2
    e = (0.5 * v2) ** (2.0 / 3.0)  # the small-strain solution, V = c sqrt(2) e^(3/4); then Newton
    for _ in range(8):
        r = math.sqrt(e * (1.0 + e))
        step = (e * (2.0 * r - e) - v2) / (2.0 * r - 2.0 * e + e * (1.0 + 2.0 * e) / r)
        e -= step
        if abs(step) <= 1e-12 * e:
            break
    kink = c * (math.sqrt(e * (1.0 + e)) - e)
    return ea_N * e, speed_m_s / math.sqrt(speed_m_s * speed_m_s + kink * kink), kink


@njit(cache=True, inline="always")
def _slide(w, u, rest, capstan):
    """The pendant through the throat (w, u, rest: LumpedArrestState.work, .u, .rest): the sides'
    shares moved so that their stretches (their tensions over the common stiffness, each falling by a
    metre per metre of rope taken in) keep within the capstan ratio; slack both: no pull."""
    e0, e1 = w[0, 0] - u[0, 0], w[1, 0] - u[1, 0]
    if e0 + e1 <= 0.0:
        return
    d = capstan_move(e0, e1, capstan, 1.0, 1.0)
    w[0, 0] -= d
    w[1, 0] += d
    rest[0] += d
    rest[1] -= d


@njit(cache=True, inline="always")
def _pickup(m, w, throat_vel, rest_m, since_s, force_out):
    """A side's struck-string pull at the catch (smith_impact: the throat's speed across the side's
    chord, the rope beyond the kink at rest), since_s [s] after it, added into force_out (3,) [N]
    with its weight, which is returned: from 1 at the catch to 0 once the kink has run the side's
    shortest mode's half wavelength (rest_m / PENDANT_MODES, at its speed), when the modes carry it
    (the modes' pull takes the rest). w: the side's LumpedArrestState.work row."""
    along = throat_vel[0] * w[5] + throat_vel[1] * w[6] + throat_vel[2] * w[7]
    n0, n1, n2 = throat_vel[0] - along * w[5], throat_vel[1] - along * w[6], throat_vel[2] - along * w[7]
    speed = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    if speed <= 0.0:
        return 0.0
    tension, sin_a, kink = smith_impact(speed, m.pendant_ea_N, m.pendant_kg_m)
    weight = max(0.0, 1.0 - since_s * kink * PENDANT_MODES / rest_m)
    # The rope leaves the throat toward its sheave (-chord), turned back from the throat's motion.
    cos_a = math.sqrt(1.0 - sin_a * sin_a)
    force_out[0] += weight * tension * (-cos_a * w[5] - sin_a * n0 / speed)
    force_out[1] += weight * tension * (-cos_a * w[6] - sin_a * n1 / speed)
    force_out[2] += weight * tension * (-cos_a * w[7] - sin_a * n2 / speed)
    return weight


@njit(cache=True, inline="always")
def lumped_arrest_step(m, st, throat, throat_vel, dt, force_out):
    """Advance by dt [s] with the throat at throat (3,) [m] moving at throat_vel (3,) [m/s];
    force_out (3,) = the cables' pull on the throat [N] (mean over the step; zero before engagement)."""
    # Every array taken out once, before the loops: a NamedTuple's field read in a loop, or a
    # NamedTuple passed on, counts a reference per array in it each time.
    u, v, x, w, rest, tension, purchase = st.u, st.v, st.crosshead, st.work, st.rest, st.tension, st.purchase
    modes, mode_rates, last_vel, wire_x_m = st.modes, st.mode_rates, st.throat_vel, st.wire_x[0]
    engaged_s, pickup = st.engaged_s, st.pickup
    mass, bar_k, bar_c, k1, c1 = m.mass, m.bar_k, m.bar_c, m.k1, m.c1
    damper_x, damper_f, damper_c, damper_return, stop_k = m.damper_x, m.damper_f, m.damper_c, m.damper_return, \
        m.stop_stiffness
    engine_p, engine_f, engine_c, crosshead_kg = m.engine_p, m.engine_f, m.engine_c, m.crosshead_kg
    sines = m.support_sines
    for i in range(3):
        force_out[i] = 0.0
    for s in range(2):
        purchase[s] = 0.0
    if math.isnan(wire_x_m):
        for s in range(2):
            tension[s] = 0.0
        return
    for s in range(2):
        d0, d1, d2 = _to_sheave(wire_x_m, m.half_span_m, m.sheave_z_m, s, throat)
        ln = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        w[s, 5], w[s, 6], w[s, 7] = d0 / ln, d1 / ln, d2 / ln
        w[s, 8] = ln
        w[s, 9] = (d0 * throat_vel[0] + d1 * throat_vel[1] + d2 * throat_vel[2]) / ln
    for s in range(2):  # the modes at the step (their waves take 0.1 s to cross), under the last step's tensions
        side_modes, side_rates, side_work = modes[s], mode_rates[s], w[s]
        pendant_modes_kick(side_rates, throat_vel, last_vel)
        pendant_supports(side_modes, side_rates, m.sheave_z_m, throat[2], m.support_N_m2, m.pendant_kg_m,
                         sines, dt)
        pendant_modes_step(side_modes, side_rates, side_work[5:8], side_work[8], side_work[9], tension[s],
                           m.pendant_kg_m, dt)
        pendant_shape(side_modes, side_rates, side_work[5:8], side_work[8], side_work[0:5])
        w[s, 0] += w[s, 8] - rest[s]
        w[s, 1] += w[s, 9]
        tension[s] = 0.0
    for i in range(3):
        last_vel[i] = throat_vel[i]
    capstan = capstan_ratio(m.throat_friction, w[0, 2] * w[1, 2] + w[0, 3] * w[1, 3] + w[0, 4] * w[1, 4])
    n = max(1, int(round(dt / m.substep_s)))
    h = dt / n
    engine_mean = 0.0
    last = mass.shape[0] - 1
    for _ in range(n):
        _slide(w, u, rest, capstan)
        pull = 0.0
        for s in range(2):
            e1 = w[s, 0] - u[s, 0]
            t1 = max(0.0, k1 * e1 + c1 * (w[s, 1] - v[s, 0])) if e1 > 0.0 else 0.0
            f_sheave = _damper(damper_x, damper_f, damper_c, damper_return, stop_k, 0, u[s, 0] - u[s, 1],
                               v[s, 0] - v[s, 1])
            f_anchor = _damper(damper_x, damper_f, damper_c, damper_return, stop_k, 1, u[s, last] - x[0],
                               v[s, last] - x[1])
            # Velocities first (symplectic Euler): each node's net pull from its two neighbours.
            v[s, 0] += h * (t1 - f_sheave) / mass[0]
            ahead = f_sheave
            for j in range(1, last):
                e = u[s, j] - u[s, j + 1]
                tb = max(0.0, bar_k[j - 1] * e + bar_c[j - 1] * (v[s, j] - v[s, j + 1])) if e > 0.0 else 0.0
                if j == 1:
                    purchase[s] += tb / n
                v[s, j] += h * (ahead - tb) / mass[j]
                ahead = tb
            v[s, last] += h * (ahead - f_anchor) / mass[last]
            pull += f_anchor
            tension[s] += t1 / n
        fe = _engine(engine_p, engine_f, engine_c, x[0], x[1])
        engine_mean += fe / n
        x[1] += h * (pull - fe) / crosshead_kg
        for s in range(2):
            for j in range(last + 1):
                u[s, j] += h * v[s, j]
        x[0] += h * x[1]
        if x[0] < 0.0:  # the battery stop
            x[0] = 0.0
            x[1] = max(x[1], 0.0)
    st.engine_N[0] = engine_mean
    for s in range(2):  # along the rope's direction at the throat, held over the step
        if pickup[s] > 0.0:
            pickup[s] = _pickup(m, w[s], throat_vel, rest[s], engaged_s[0], force_out)
        for i in range(3):
            force_out[i] += (1.0 - pickup[s]) * tension[s] * w[s, 2 + i]
    engaged_s[0] += dt


@njit(cache=True, error_model="numpy")
def lumped_arrest_run(m, st, wire_x_m, throat, dts, forces, payout):
    """lumped_arrest_step over a recorded throat path, the wire at wire_x_m [m] caught where the
    throat crosses it: throat (n, 6) position [m] and velocity [m/s], dts (n,) [s] the step ending
    at each row (the first row only starts the run) -> forces (n, 3) [N], payout (n,) [m]."""
    for k in range(1, throat.shape[0]):
        if math.isnan(st.wire_x[0]) and throat[k, 0] > wire_x_m:
            lumped_engage(m, st, wire_x_m, throat[k, :3])
        lumped_arrest_step(m, st, throat[k, :3], throat[k, 3:], dts[k], forces[k])
        payout[k] = st.crosshead[0]
