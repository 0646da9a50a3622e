"""A run's time histories as view tracks: the aircraft's pose, hook and struts, the engaged wire,
and the time-series groups of scene.PLOT_GROUPS, from the approach log (simulation LOG_CHANNELS),
the trap log (fullorder.arrest CHANNELS, either backend) or the HIL loop's frames (live.py)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from fullorder.arrest import COL, GEAR_NAMES, GRAVITY_MPS2
from fullorder.components.arresting_gear import BELOW_DECK_M
from rom.lumped.arresting_gear import CROSSHEAD_GAP_M

from ..scenario.simulation import LOG
from .scene import Scene

DEG = 180.0 / math.pi


@dataclass
class Tracks:
    """n samples of a run on the scenario's clock; positions in the landing-area frame (z down)."""
    t_s: np.ndarray              # (n,) s
    cg_m: np.ndarray             # (n, 3) centre of gravity
    quat_wxyz: np.ndarray        # (n, 4) attitude body (FRD) -> landing-area frame
    hook_theta_rad: np.ndarray   # (n,) hook angle below the body's aft axis
    stroke_m: np.ndarray         # (n, 3) strut strokes: nose, main left, main right
    wire: np.ndarray             # (n,) engaged wire (1-based), 0 while none is
    series: dict = field(default_factory=dict)  # PLOT_GROUPS key -> (n, k) values

    def hook_tip_m(self, scene: Scene, i: np.ndarray) -> np.ndarray:
        """(len(i), 3) the hook's point in the landing-area frame at the samples i."""
        tip_b = scene.hook_tip_b(self.hook_theta_rad[i])
        return self.cg_m[i] + Rotation.from_quat(self.quat_wxyz[i], scalar_first=True).apply(tip_b)


def _decel_g(t: np.ndarray, forward_mps: np.ndarray) -> np.ndarray:
    """Deceleration along the landing axis [g] (positive slowing down)."""
    if len(t) < 2:
        return np.zeros(len(t))
    return -np.gradient(forward_mps, t) / GRAVITY_MPS2


def cable_segments(snapshots: list, t0_s: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """The full-order arresting gear's cables from the trap's snapshots: every bar among the wire's
    nodes (the pendant, and the purchase cables on their unfolded line below the deck) and each
    pendant end's run to its deck sheave. Times [s, scenario clock] and, per snapshot, (n, 2, 3)
    segments in the landing-area frame."""
    times, segments = [], []
    for seg in snapshots:
        if "wire" not in seg.node_ranges:
            continue
        a, m = seg.arrays, seg.model
        first, stop = seg.node_ranges["wire"]
        inside = lambda nodes: (nodes >= first) & (nodes < stop)  # noqa: E731
        bars = m.bars.nodes[inside(m.bars.nodes).all(axis=1)]
        over = inside(m.sheave_cables.nodes[:, 0])
        ends, sheaves = m.sheave_cables.nodes[over, 0], m.sheave_cables.sheave[over]
        dof = a["dof"][:, :3]
        for t, u in zip(a["t_s"], a["u"]):
            x = a["x0"] + np.where(dof >= 0, u[np.maximum(dof, 0)], 0.0)
            times.append(t + t0_s)
            segments.append(np.concatenate([x[bars], np.stack([x[ends], sheaves], axis=1)]))
    return np.array(times), segments


def lumped_cable_segments(scene: Scene, lines: np.ndarray) -> list[np.ndarray]:
    """The ROM's lumped purchase cables from rows of rom.runtime.arresting_gear_line (engaged rows
    only): each side's nodes, displaced toward the deck, and the crosshead on the full-order
    model's unfolded below-deck line (as cable_segments draws it). Per row, (2 n, 2, 3) segments in
    the landing-area frame."""
    rest = scene.purchase_rest_m
    n = len(rest)
    out = []
    for row in lines:
        wire_x, payout, u = row[0], row[1], row[2:2 + 2 * n].reshape(2, n)
        x = np.column_stack([wire_x + rest - u, np.full(2, wire_x + rest[-1] + CROSSHEAD_GAP_M - payout)])
        pts = np.stack([x, np.zeros_like(x), np.full_like(x, BELOW_DECK_M)], axis=-1)  # (2, n + 1, 3)
        out.append(np.stack([pts[:, :-1], pts[:, 1:]], axis=2).reshape(2 * n, 2, 3))
    return out


def cue_series(scene: Scene, hook_x_m, lateral_m, hook_height_m, aim_height_m, range_m, closure_mps, sink_mps,
               alpha_rad) -> dict:
    """The pilot's cues on the approach: the optical landing system's meatball (the hook's angle above
    the aim point less the beam's, deg), line-up (m, starboard +), the AoA indexer (deg above the
    on-speed angle of attack: + slow) and the wire the hook would catch on its present flight path
    (touchdown where the path meets the deck; 0: past the last wire)."""
    glide = np.degrees(np.arctan2(aim_height_m, np.maximum(range_m, 1.0)) - math.atan(scene.beam_tan))
    x_td = hook_x_m + hook_height_m * closure_mps / np.maximum(sink_mps, 0.1)
    nxt = np.searchsorted(scene.wires_x_m, x_td)  # the first wire past the touchdown point
    wire = np.where(nxt < len(scene.wires_x_m), nxt + 1, 0).astype(float)
    return {"glide_slope_deviation_deg": glide[:, None], "lineup_deviation_m": np.asarray(lateral_m)[:, None],
            "aoa_indexer_deg": DEG * (alpha_rad - scene.alpha_on_speed_rad)[:, None], "wire_predicted": wire[:, None]}


def _landing_heading(scene: Scene) -> float:
    return scene.heading_rad + scene.angled_rad


def approach_tracks(log: np.ndarray, scene: Scene) -> Tracks:
    """The airborne phases (LOG rows): the hook's place relative to the aim point in the level
    landing frame gives the position; the NED attitude is turned onto the landing axis."""
    c = lambda k: log[:, LOG[k]]  # noqa: E731
    t = c("t_s")
    psi = _landing_heading(scene)
    rot = Rotation.from_euler("z", -psi) * Rotation.from_euler("ZYX", np.column_stack(
        [c("yaw_rad"), c("pitch_rad"), c("roll_rad")]))
    hook = np.column_stack([scene.aim_x_m - c("range_m"), c("lateral_m"), -c("aim_height_m")])
    cg = hook - rot.apply(scene.hook_point_b_m)
    n = len(t)
    yaw = np.angle(np.exp(1j * (c("yaw_rad") - psi)))
    series = {
        "airspeed_mps": c("airspeed_mps")[:, None],
        "sink_rate_mps": -c("climb_rate_mps")[:, None],
        "angle_of_attack_deg": DEG * c("alpha_rad")[:, None],
        "attitude_deg": DEG * np.column_stack([c("roll_rad"), c("pitch_rad"), yaw]),
        "controls_deg": DEG * np.column_stack([c(k) for k in ("elevator_rad", "aileron_rad", "rudder_rad",
                                                              "flap_rad")]),
        "throttle": c("throttle")[:, None],
        "deceleration_g": _decel_g(t, -c("range_rate_mps"))[:, None],
        **cue_series(scene, hook[:, 0], c("lateral_m"), c("hook_height_m"), c("aim_height_m"), c("range_m"),
                     -c("range_rate_mps"), -c("climb_rate_mps"), c("alpha_rad")),
    }
    return Tracks(t, cg, rot.as_quat(scalar_first=True), np.full(n, scene.hook_deployed_rad), np.zeros((n, 3)),
                  np.zeros(n, dtype=np.int64), series)


def trap_tracks(log: np.ndarray, t0_s: float, scene: Scene, wind_m_s: np.ndarray, surfaces_rad: np.ndarray) -> Tracks:
    """The trap (CHANNELS rows, t from the handover at scenario time t0_s) with the air's velocity
    wind_m_s (landing-area frame) and the surfaces locked at surfaces_rad."""
    c = lambda k: log[:, COL[k]]  # noqa: E731
    t = c("t_s") + t0_s
    n = len(t)
    cg = np.column_stack([c("x_m"), c("y_m"), c("z_m")])
    q = np.column_stack([c(k) for k in ("quat_w", "quat_x", "quat_y", "quat_z")])
    rot = Rotation.from_quat(q, scalar_first=True)
    throat = np.column_stack([c("throat_x_m"), c("throat_y_m"), c("throat_z_m")])
    if np.any(throat != 0.0):  # the full-order hook: its angle from where the throat is
        d = rot.inv().apply(throat - cg) - scene.hook_pivot_b_m
        theta = np.arctan2(d[:, 2], -d[:, 0])
    else:                      # the ROM's lumped hook logs its angle
        theta = c("hook_pitch_rad")
    v = np.column_stack([c("vx_mps"), c("vy_mps"), c("vz_mps")])
    v_air_b = rot.inv().apply(v - wind_m_s)
    kN = lambda *keys: np.column_stack([c(k) for k in keys]) / 1e3  # noqa: E731
    series = {
        "hook_load_kN": kN("hook_load_N"),
        "cable_tension_kN": kN("cable_left_N", "cable_right_N", "purchase_left_N", "purchase_right_N"),
        "gear_vertical_kN": kN(*(f"{g}_tire_N" for g in GEAR_NAMES)),
        "gear_lateral_kN": kN(*(f"{g}_tire_lat_N" for g in GEAR_NAMES)),
        "strut_stroke_m": np.column_stack([c(f"{g}_stroke_m") for g in GEAR_NAMES]),
        "buffer_hydraulic_kN": kN(*(f"{g}_oil_N" for g in GEAR_NAMES)),
        "airspeed_mps": np.linalg.norm(v_air_b, axis=1)[:, None],
        "sink_rate_mps": c("vz_mps")[:, None],
        "angle_of_attack_deg": DEG * np.arctan2(v_air_b[:, 2], v_air_b[:, 0])[:, None],
        "attitude_deg": DEG * np.column_stack([c("roll_rad"), c("pitch_rad"), c("yaw_rad")]),
        "controls_deg": np.tile(DEG * np.asarray(surfaces_rad, dtype=float), (n, 1)),
        "deceleration_g": _decel_g(t, c("vx_mps"))[:, None],
    }
    # What a backend does not model stays zero in its log (the ROM's oil load): not drawn.
    series = {k: v for k, v in series.items() if np.any(v != 0.0)}
    wire = np.where(c("engaged") > 0.5, np.rint(c("wire")), 0).astype(np.int64)
    return Tracks(t, cg, q, theta, np.column_stack([c(f"{g}_stroke_m") for g in GEAR_NAMES]), wire, series)

