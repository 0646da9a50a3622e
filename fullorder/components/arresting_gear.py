"""MK7-like arresting gear for one wire, in the landing-area frame (x along the landing axis, y to
starboard, z down, origin on the deck at the ramp).

- Deck pendant: a string of tension-only bars between the two terminals (a wire rope's bending length
  sqrt(EI/T) is centimetres under load, and a rope's soft torsion on beams twists without bound as it
  slides through the throat), fine elements around the expected engagement point, resting on its
  wire supports (stand-off contact with the deck).
- Purchase cables: from each terminal over its deck sheave (sheave_cable element) onto an unfolded
  below-deck line of tension-only bars; in series a deck-sheave damper, then, at the dead end, an
  anchor damper into the engine's crosshead. Both cables pull the one crosshead node, whose
  coordinate is the payout p per cable (the reeving ratio n turns it into ram travel x_r = p / n).
- Engine: force on the crosshead F = F_acc(p) + c(p) (dp/dt)^2 with the accumulator
  F_acc = A_r p_0 (V_0 / (V_0 - A_r p / n))^k / n and the constant-runout valve
  c(p) = rho A_r^3 / (2 C_d^2 n^3 A_v(p)^2). The valve area A_v(p; W) is cut so that an aircraft of
  the set weight W engaging centred at the design speed V_d with the design thrust T_d, on a rigid
  pendant, sees a constant crosshead force F* = (W_c V_d^2 / 2 + T_d S) / p_d and stops at the design
  runout S (physics.md 1.2 [D]), with W_c = m_E W: the cam is cut for an aircraft m_E >= 1 times
  heavier than the setting. The margin covers what the rigid-pendant picture misses (the dampers'
  yielding and the pendant's inertia delay the load early in the run): the aircraft then runs slower
  than the cam expects and the load falls off toward the end, so it stops before the valve closes
  instead of against it (which would spike the load). Toward the end the cam's opening stops
  shrinking where V falls below r_t V_d (the terminal speed ratio): an aircraft arriving there faster
  than the cam expects finishes its run at about F* instead of against a closed valve; past the design
  runout the valve closes, its area falling linearly to the leakage area over valve_closing_m of payout. With p = sqrt(D^2 + l0^2) - l0 the payout at travel D, p_d = p(S),
  sin(theta) = D / sqrt(D^2 + l0^2) and the speed V^2 = V_d^2 + 2 (T_d D - F* p) / W on the way,
  c(p) = (F* - F_acc(p)) / (sin^2(theta) V^2). The crosshead lags the geometric payout by what the
  dampers' strokes and the purchase cable's stretch at F*/2 take up: the cam is cut on the crosshead
  travel with that lag added. The speed left in c (through the accumulator's and the thrust's
  shares) is why the runout drifts a little with the engaging speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import ModelBuilder

GRAVITY_MPS2 = 9.80665
BELOW_DECK_M = 5.0  # depth of the unfolded below-deck line (bookkeeping only)
BREAKAWAY_M = 0.005  # payout over which the crosshead leaves its battery stop
DAMPER_LENGTH_M = 0.5  # the deck-sheave and anchor dampers' length in their purchase cable


@dataclass(frozen=True)
class ArrestingGearParts:
    """Node and element indices of one wire's gear in the builder."""
    pendant: list           # pendant node indices, port to starboard
    pendant_bars: list      # the bars between them, port to starboard
    fine: list              # the pendant nodes of the fine zone (hook contact candidates)
    fine_bars: list         # the pendant bars between them
    crosshead: int          # payout node
    sheave_cables: tuple    # (port, starboard) sheave-cable element indices
    engine_spring: int
    x_wire_m: float


def payout_lag(gear: dict) -> float:
    """Geometric payout [m] the crosshead lags by at the design force: damper strokes and cable stretch."""
    e, pc = gear["engine"], gear["purchase_cable"]
    l0 = 0.5 * gear["pendant"]["sheave_span_m"]
    p_d = math.hypot(e["design_runout_m"], l0) - l0
    f_star = (0.5 * e["energy_margin"] * e["weight_setting_kg"] * e["design_speed_mps"] ** 2
              + e["design_thrust_N"] * e["design_runout_m"]) / p_d
    stretch = 0.5 * f_star * (pc["below_deck_length_m"] + l0) / pc["axial_stiffness_N"]
    return gear["sheave_damper"]["stroke_m"] + gear["anchor_damper"]["stroke_m"] + stretch


def valve_area(gear: dict, payout_m: np.ndarray) -> np.ndarray:
    """CRO valve opening A_v [m^2] over crosshead payout per cable [m] for the weight setting (module
    docstring)."""
    e, pend = gear["engine"], gear["pendant"]
    l0 = 0.5 * pend["sheave_span_m"]
    n, ar = e["reeving_ratio"], e["ram_area_m2"]
    w = e["energy_margin"] * e["weight_setting_kg"]
    v_d, t_d, s_d = e["design_speed_mps"], e["design_thrust_N"], e["design_runout_m"]
    p_d = math.hypot(s_d, l0) - l0
    f_star = (0.5 * w * v_d ** 2 + t_d * s_d) / p_d
    p = np.clip(np.asarray(payout_m, float) + payout_lag(gear), 1e-6, None)
    d = np.sqrt((p + l0) ** 2 - l0 ** 2)
    sin2 = (d / (p + l0)) ** 2
    v2 = np.maximum(v_d ** 2 + 2.0 * (t_d * d - f_star * p) / w, (e["terminal_speed_ratio"] * v_d) ** 2)
    c = np.maximum(f_star - accumulator_force(gear, payout_m), 1.0) / (sin2 * v2)
    # Past the design runout the valve closes over valve_closing_m of payout (area ~ the distance left).
    left = np.clip((p_d + e["valve_closing_m"] - p) / e["valve_closing_m"], 0.0, 1.0)
    c = np.where(p > p_d, c / np.maximum(left, 1e-12) ** 2, c)
    area = np.sqrt(e["fluid_density_kg_m3"] * ar ** 3 / (2.0 * e["discharge_coefficient"] ** 2 * n ** 3 * c))
    return np.maximum(area, e["min_valve_area_m2"])


def accumulator_force(gear: dict, payout_m) -> np.ndarray:
    """Accumulator share of the crosshead force [N] over payout per cable [m]."""
    e = gear["engine"]
    n, ar, v0 = e["reeving_ratio"], e["ram_area_m2"], e["accumulator_gas_volume_m3"]
    ratio = v0 / (v0 - ar * np.minimum(np.asarray(payout_m, float) / n, 0.95 * v0 / ar))
    return ar * e["accumulator_pressure_Pa"] * ratio ** e["accumulator_exponent"] / n


def _pendant_stations(gear: dict, y_fine: float) -> np.ndarray:
    """Pendant node y positions [m]: fine elements within fine_half_width_m of y_fine."""
    p = gear["pendant"]
    half = 0.5 * p["sheave_span_m"] - p["terminal_gap_m"]
    lo, hi = max(-half, y_fine - p["fine_half_width_m"]), min(half, y_fine + p["fine_half_width_m"])
    if hi - lo < 2.0 * p["fine_element_m"]:
        raise ValueError(f"engagement point y = {y_fine:.2f} m is outside the pendant (half span {half:.2f} m)")

    def part(a, b, h):
        return np.linspace(a, b, max(1, int(math.ceil((b - a) / h))) + 1)

    ys = np.concatenate([part(-half, lo, p["coarse_element_m"])[:-1] if lo > -half else [],
                         part(lo, hi, p["fine_element_m"]),
                         part(hi, half, p["coarse_element_m"])[1:] if hi < half else []])
    return ys


def purchase_line_m(gear: dict) -> np.ndarray:
    """(segments + 1,) m: the places of a purchase cable's below-deck nodes along the unfolded line,
    from below the deck sheave: node 0 there, node 1 past the deck-sheave damper (DAMPER_LENGTH_M, in
    place of the first segment), then the ends of the second to the last segment, so that the line is
    below_deck_length_m long (the anchor damper follows the last node)."""
    pc = gear["purchase_cable"]
    seg = pc["below_deck_length_m"] / pc["segments"]
    return np.concatenate([[0.0, DAMPER_LENGTH_M], np.arange(2, pc["segments"] + 1) * seg])


def damper_table(d: dict, ea_over_l: float):
    """Elongation -> force of a preloaded yielding damper in a cable: stiff to the preload, then its
    soft stiffness over the stroke, then stiff again at the stop; slack below zero."""
    x_pre = d["preload_N"] / ea_over_l
    x_end = x_pre + d["stroke_m"]
    f_end = d["preload_N"] + d["stiffness_N_m"] * d["stroke_m"]
    x = [-1.0, 0.0, x_pre, x_end, x_end + 1.0]
    f = [-1.0e3, 0.0, d["preload_N"], f_end, f_end + ea_over_l]
    return x, f


def add_arresting_gear(b: ModelBuilder, gear: dict, x_wire_m: float, y_fine_m: float) -> ArrestingGearParts:
    """Add one wire's arresting gear at x_wire_m from the ramp; fine pendant elements around y_fine_m."""
    p, pc, e = gear["pendant"], gear["purchase_cable"], gear["engine"]
    l0 = 0.5 * p["sheave_span_m"]
    z = -p["height_m"]
    # Pendant: a wire rope as a string of tension-only bars with its hysteresis as axial damping; its
    # bending length sqrt(EI/T) is centimetres under load, so bending and torsion are left out.
    ys = _pendant_stations(gear, y_fine_m)
    nodes = [b.add_node((x_wire_m, y, z), 3) for y in ys]
    for k in (0, len(nodes) - 1):
        b.add_mass(nodes[k], p["terminal_mass_kg"])
    pendant_bars = [b.add_bar(i, j, p["axial_stiffness_N"], p["linear_density_kg_m"], damping=p["axial_damping_N_s"],
                              tension_only=True) for i, j in zip(nodes[:-1], nodes[1:])]
    weight = p["linear_density_kg_m"] * GRAVITY_MPS2
    for k, n in enumerate(nodes):
        b.add_plane_contact(n, p["support_stiffness_N_m"], damping=0.0, friction=p["support_friction"],
                            slip_velocity=0.05, onset=weight * 2.0 / p["support_stiffness_N_m"], offset=p["height_m"])
    fine = [n for n, y in zip(nodes, ys) if abs(y - y_fine_m) <= p["fine_half_width_m"] + 1e-9]
    fine_bars = [k for k, y0, y1 in zip(pendant_bars, ys[:-1], ys[1:])
                 if max(abs(y0 - y_fine_m), abs(y1 - y_fine_m)) <= p["fine_half_width_m"] + 1e-9]
    # Below deck: one unfolded line along +x at depth, both cables on it (their nodes overlap, and
    # touch nothing).
    seg = pc["below_deck_length_m"] / pc["segments"]
    origin = np.array([x_wire_m, 0.0, BELOW_DECK_M])
    axis = np.array([1.0, 0.0, 0.0])
    ea_l = pc["axial_stiffness_N"] / seg
    cables = []
    crosshead_x = origin[0] + pc["below_deck_length_m"] + 2.0
    crosshead = b.add_node((crosshead_x, 0.0, BELOW_DECK_M), 3, e["effective_mass_kg"])
    b.fix(crosshead, (1, 2))
    for side, terminal in ((-1.0, nodes[0]), (1.0, nodes[-1])):
        sheave = np.array([x_wire_m, side * l0, z])
        line = []
        stations = purchase_line_m(gear)
        for k in range(pc["segments"] + 2):  # the line's nodes, then the anchor damper's far end
            x = origin[0] + stations[k] if k <= pc["segments"] else origin[0] + stations[-1] + DAMPER_LENGTH_M
            nd = b.add_node((x, 0.0, BELOW_DECK_M), 3)
            b.fix(nd, (1, 2))
            line.append(nd)
        b.add_mass(line[0], 0.25 * seg * pc["linear_density_kg_m"])
        cables.append(b.add_sheave_cable(terminal, line[0], sheave, origin, axis, pc["axial_stiffness_N"],
                                         damping=pc["axial_damping_N_s"]))
        sd = gear["sheave_damper"]
        x_t, f_t = damper_table(sd, ea_l)
        b.add_spring(line[0], line[1], x_t, f_t, damping=sd["damping_N_s2_m2"], exponent=2.0,
                     shortening_ratio=sd["return_ratio"])
        for k in range(1, pc["segments"]):
            b.add_bar(line[k], line[k + 1], pc["axial_stiffness_N"], pc["linear_density_kg_m"],
                      damping=pc["axial_damping_N_s"], tension_only=True)
        ad = gear["anchor_damper"]
        x_t, f_t = damper_table(ad, ea_l)
        b.add_spring(line[-2], line[-1], x_t, f_t, damping=ad["damping_N_s2_m2"], exponent=2.0,
                     shortening_ratio=ad["return_ratio"])
        # Dead end into the crosshead: taut rope, 1.5 m.
        b.add_bar(line[-1], crosshead, pc["axial_stiffness_N"], 1.5 * pc["linear_density_kg_m"],
                  damping=pc["axial_damping_N_s"], tension_only=True)
    # Engine: crosshead against its anchor ahead on the line; elongation = payout. At battery (zero
    # payout) the crosshead rests on its stop, so the accumulator's force builds over BREAKAWAY_M.
    grid, force, c = engine_table(gear)
    c0 = float(c.max())
    anchor = np.array([crosshead_x + 10.0, 0.0, BELOW_DECK_M])
    engine = b.add_spring(crosshead, None, grid, force, damping=c0, exponent=2.0, anchor=anchor,
                          damping_shape=c / c0)
    return ArrestingGearParts(nodes, pendant_bars, fine, fine_bars, crosshead, tuple(cables), engine, x_wire_m)


def engine_table(gear: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The engine on the crosshead over payout per cable p [m]: F = force(p) + c(p) (dp/dt)^2, as
    tables (p, force [N], c [N s^2/m^2]); at battery (p <= 0) it rests on its stop."""
    e = gear["engine"]
    grid = np.concatenate([[-1.0, 0.0], BREAKAWAY_M + np.linspace(0.0, 1.0, 80) ** 2 * _design_payout(gear) * 1.2])
    force = accumulator_force(gear, np.maximum(grid, 0.0))
    force[:2] = (-1.0e7, 0.0)
    area_v = valve_area(gear, np.maximum(grid, BREAKAWAY_M))
    c = e["fluid_density_kg_m3"] * e["ram_area_m2"] ** 3 / (2.0 * e["discharge_coefficient"] ** 2
                                                           * e["reeving_ratio"] ** 3 * area_v ** 2)
    return grid, force, c


def _design_payout(gear: dict) -> float:
    l0 = 0.5 * gear["pendant"]["sheave_span_m"]
    return math.hypot(gear["engine"]["design_runout_m"], l0) - l0


def point_mass_runout(gear: dict, speed_mps: float, mass_kg: float, dt_s: float = 4e-4, thrust_N: float = 0.0) -> float:
    """Travel [m] from engagement to rest of a point mass caught centred at speed_mps by one wire's
    gear (no airframe, gear or hook: the engine and cable alone), with a constant thrust."""
    from ..solver import Solver
    from ..model import new_state

    b = ModelBuilder()
    hook = b.add_node((-0.3, 0.0, -gear["pendant"]["height_m"]), 3, mass_kg)
    b.fix(hook, (2,))
    parts = add_arresting_gear(b, gear, 0.0, 0.0)
    b.add_cable_contact(hook, parts.fine, 0.05, 2e8, capture=True, cable_bars=parts.fine_bars, damping=1e8,
                        friction=0.1, onset=2e-3)
    if thrust_N:
        b.load(hook, 0, [0.0, 1.0], [thrust_N, thrust_N])
    model = b.build()
    st = new_state(model)
    d = model.dof[hook, 0]
    st.v[d] = speed_mps
    solver = Solver(model, dt_s)
    solver.start(st)
    x0 = None
    for _ in range(int(20.0 / dt_s)):
        solver.step(st)
        if x0 is None and st.segment_capture_t[0] >= 0.0:
            x0 = st.u[d]
        if x0 is not None and st.v[d] <= 0.0:
            return float(st.u[d] - x0)
    raise RuntimeError(f"the point mass at {speed_mps} m/s did not stop within 20 s")
