"""A lumped reduction of the full-order arresting gear (fullorder/components/arresting_gear.py):
the same engine, dampers and cables, each purchase cable on the full-order model's nodes, moving
along the cable only, driven by the hook throat's path; no fitted parameter.

Per side s (port, starboard), along the cable from the throat to the engine:
  throat -[pendant side and sheave cable, tension-only spring k1, dashpot c1]- node 0
         -[sheave damper]- node 1 -[purchase-cable bars, tension-only]- ... node n-1
         -[anchor damper]- crosshead,
the n = segments + 1 nodes and their bars those of the full-order below-deck line (its taut 1.5 m
dead end into the crosshead taken as rigid), the crosshead shared by both sides (its coordinate the
payout per cable, as in the full-order model), against the engine F = F_acc(p) + c(p) (dp/dt)^2
(engine_table) and its battery stop at p = 0. Each side pays out its geometric length: the
distance from the throat to its deck sheave less its share of the pendant, which starts as that
distance at engagement
(lumped_engage: the wire caught, at the throat's place then) and changes as the pendant slides
through the throat: frictionless up to the capstan law, the sides' pendant tensions kept within
exp(mu theta) of each other (mu the throat's friction, theta the rope's turn at the throat), the
full-order throat's law (fullorder/elements/segment_contact.py update_slides). One model
serves every wire of a carrier (they share the configuration). The dampers are the full-order
tables (damper_table) with quadratic damping, slower while they return. Explicit symplectic Euler
at SUBSTEP_S (on the held-out landings' throat paths the 10 Hz hook load is the same from 1e-4 to
5e-4 s); the tensions reported are their means over the frame (a tension-only contact resolved at
the substep makes the last substep's value a biased sample).

Frame: the landing-area frame (x along the landing axis, y to starboard, z down).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fullorder.components.arresting_gear import damper_table, engine_table, purchase_line_m
from fullorder.elements.segment_contact import capstan_move, capstan_ratio

SUBSTEP_S = 2.5e-4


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
    work: np.ndarray       # (2, 5) per side: payout [m], its rate [m/s], unit vector to the sheave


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
    mass = np.zeros(bars.size + 2)
    mass[0] = 0.25 * seg * rho + 0.5 * p["terminal_mass_kg"]
    mass[1:-1] += 0.5 * rho * bars
    mass[2:] += 0.5 * rho * bars
    dead_end_kg = 1.5 * 1.5 * rho  # each side's 1.5 m dead-end rope into the crosshead, 1.5 times as dense
    crosshead_kg = e["effective_mass_kg"] + 2.0 * 0.5 * dead_end_kg
    return LumpedArrestingGear(
        float(l0), float(z), k1,
        p["axial_damping_N_s"] / side, pc["axial_stiffness_N"] / bars, pc["axial_damping_N_s"] / bars, mass,
        crosshead_kg, np.array(xs, float), np.array(fs, float),
        np.array(cs, float), np.array(rs, float), ea_l, grid[1:].copy(), force[1:].copy(), c[1:].copy(),
        float(substep_s), rest, float(throat_friction))


def new_lumped_state(m: LumpedArrestingGear) -> LumpedArrestState:
    n = m.mass.shape[0]
    return LumpedArrestState(np.zeros((2, n)), np.zeros((2, n)), np.zeros(2), np.full(1, np.nan), np.zeros(2),
                             np.zeros(2), np.zeros(2), np.zeros(1), np.zeros((2, 5)))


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
def _to_sheave(m, st, s, throat):
    """Throat minus side s's deck sheave (frame) [m]."""
    return throat[0] - st.wire_x[0], throat[1] - (2 * s - 1) * m.half_span_m, throat[2] - m.sheave_z_m


@njit(cache=True)
def lumped_engage(m, st, wire_x_m, throat):
    """The wire at wire_x_m [m] caught with the throat at throat (3,) [m]: from here each side pays
    out its length beyond this one."""
    st.wire_x[0] = wire_x_m
    for s in range(2):
        d0, d1, d2 = _to_sheave(m, st, s, throat)
        st.rest[s] = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, inline="always")
def _damper(m, k, e, rate):
    """Force [N] of damper k (0 sheave, 1 anchor) at elongation e [m] and its rate [m/s]."""
    if e <= 0.0:
        return 0.0
    x, f = m.damper_x[k], m.damper_f[k]
    if e >= x[3]:
        fs = f[3] + (e - x[3]) * m.stop_stiffness
    else:
        i = 0
        while e > x[i + 1]:
            i += 1
        fs = f[i] + (f[i + 1] - f[i]) * (e - x[i]) / (x[i + 1] - x[i])
    c = m.damper_c[k] * (m.damper_return[k] if rate < 0.0 else 1.0)
    return max(0.0, fs + c * rate * abs(rate))


@njit(cache=True, inline="always")
def _engine(m, p, rate):
    """The engine's force [N] on the crosshead at payout p [m] and its rate."""
    if p <= 0.0:
        return 0.0
    xs = m.engine_p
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
    f = m.engine_f[i] + w * (m.engine_f[i + 1] - m.engine_f[i])
    c = m.engine_c[i] + w * (m.engine_c[i + 1] - m.engine_c[i])
    return f + c * rate * abs(rate)


@njit(cache=True, inline="always")
def _slide(st, capstan):
    """The pendant through the throat: the sides' shares moved so that their stretches (their
    tensions over the common stiffness, each falling by a metre per metre of rope taken in) keep
    within the capstan ratio; slack both: no pull."""
    w, u = st.work, st.u
    e0, e1 = w[0, 0] - u[0, 0], w[1, 0] - u[1, 0]
    if e0 + e1 <= 0.0:
        return
    d = capstan_move(e0, e1, capstan, 1.0, 1.0)
    w[0, 0] -= d
    w[1, 0] += d
    st.rest[0] += d
    st.rest[1] -= d


@njit(cache=True, inline="always")
def lumped_arrest_step(m, st, throat, throat_vel, dt, force_out):
    """Advance by dt [s] with the throat at throat (3,) [m] moving at throat_vel (3,) [m/s];
    force_out (3,) = the cables' pull on the throat [N] (mean over the step; zero before engagement)."""
    for i in range(3):
        force_out[i] = 0.0
    for s in range(2):
        st.tension[s] = 0.0
        st.purchase[s] = 0.0
    if math.isnan(st.wire_x[0]):
        return
    w = st.work
    for s in range(2):
        d0, d1, d2 = _to_sheave(m, st, s, throat)
        ln = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        w[s, 0] = ln - st.rest[s]
        w[s, 1] = (d0 * throat_vel[0] + d1 * throat_vel[1] + d2 * throat_vel[2]) / ln
        w[s, 2], w[s, 3], w[s, 4] = -d0 / ln, -d1 / ln, -d2 / ln
    n = max(1, int(round(dt / m.substep_s)))
    h = dt / n
    u, v, x = st.u, st.v, st.crosshead
    engine_mean = 0.0
    last = m.mass.shape[0] - 1
    capstan = capstan_ratio(m.throat_friction, w[0, 2] * w[1, 2] + w[0, 3] * w[1, 3] + w[0, 4] * w[1, 4])
    for _ in range(n):
        _slide(st, capstan)
        pull = 0.0
        for s in range(2):
            us, vs = u[s], v[s]
            e1 = w[s, 0] - us[0]
            t1 = max(0.0, m.k1 * e1 + m.c1 * (w[s, 1] - vs[0])) if e1 > 0.0 else 0.0
            f_sheave = _damper(m, 0, us[0] - us[1], vs[0] - vs[1])
            f_anchor = _damper(m, 1, us[last] - x[0], vs[last] - x[1])
            # Velocities first (symplectic Euler): each node's net pull from its two neighbours.
            vs[0] += h * (t1 - f_sheave) / m.mass[0]
            ahead = f_sheave
            for j in range(1, last):
                e = us[j] - us[j + 1]
                tb = max(0.0, m.bar_k[j - 1] * e + m.bar_c[j - 1] * (vs[j] - vs[j + 1])) if e > 0.0 else 0.0
                if j == 1:
                    st.purchase[s] += tb / n
                vs[j] += h * (ahead - tb) / m.mass[j]
                ahead = tb
            vs[last] += h * (ahead - f_anchor) / m.mass[last]
            pull += f_anchor
            st.tension[s] += t1 / n
        fe = _engine(m, x[0], x[1])
        engine_mean += fe / n
        x[1] += h * (pull - fe) / m.crosshead_kg
        for s in range(2):
            for j in range(last + 1):
                u[s, j] += h * v[s, j]
        x[0] += h * x[1]
        if x[0] < 0.0:  # the battery stop
            x[0] = 0.0
            x[1] = max(x[1], 0.0)
    st.engine_N[0] = engine_mean
    for s in range(2):
        for i in range(3):
            force_out[i] += st.tension[s] * w[s, 2 + i]


@njit(cache=True)
def lumped_arrest_run(m, st, wire_x_m, throat, dts, forces, payout):
    """lumped_arrest_step over a recorded throat path, the wire at wire_x_m [m] caught where the
    throat crosses it: throat (n, 6) position [m] and velocity [m/s], dts (n,) [s] the step ending
    at each row (the first row only starts the run) -> forces (n, 3) [N], payout (n,) [m]."""
    for k in range(1, throat.shape[0]):
        if math.isnan(st.wire_x[0]) and throat[k, 0] > wire_x_m:
            lumped_engage(m, st, wire_x_m, throat[k, :3])
        lumped_arrest_step(m, st, throat[k, :3], throat[k, 3:], dts[k], forces[k])
        payout[k] = st.crosshead[0]
