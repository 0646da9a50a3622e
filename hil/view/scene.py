"""The deck scene (static geometry in the view frame) and the blueprint that lays the view out.

The landing-area frame of the simulation (x along the landing axis from the ramp, y to starboard,
z down) maps onto the view frame (x, y to port, z up) by p_view = S p with S = diag(1, -1, -1), a
half turn about x; a body-frame (FRD) point maps the same way, so a body -> landing-area attitude
q = (w, x, y, z) becomes (w, x, -y, -z) in the view."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fullorder.components.arresting_gear import purchase_line_m

from ..airframe.model import hook_point_body
from ..config import Config

FLIP = np.array([1.0, -1.0, -1.0])  # S: landing-area frame (z down) <-> view frame (z up)
GLIDE_PATH_RANGE_M = 800.0           # how far aft of the aim point the ideal glide path is drawn
WIRE_HEIGHT_M = 0.05                 # the pendants are drawn this far above the deck
CHASE_EYE_M = (-45.0, 30.0, 18.0)    # the 3D view's eye at the start, view frame (it then follows the aircraft)


def to_view(p: np.ndarray) -> np.ndarray:
    """Points (..., 3) in the landing-area frame or the body frame (FRD) -> view frame (z up)."""
    return np.asarray(p, dtype=float) * FLIP


def quat_to_view_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    """Attitudes (..., 4) body (FRD) -> landing-area frame, scalar first -> body (FLU) -> view frame,
    scalar last (rerun's order)."""
    q = np.asarray(q_wxyz, dtype=float)
    return np.stack([q[..., 1], -q[..., 2], -q[..., 3], q[..., 0]], axis=-1)


@dataclass(frozen=True)
class Scene:
    """The configured deck and aircraft geometry [m]: landing-area frame (deck) and body frame FRD
    (aircraft), as the configuration gives them."""
    wires_x_m: np.ndarray            # (n,) wire positions from the ramp
    sheave_half_span_m: float        # deck sheave to the centreline
    landing_length_m: float
    landing_width_m: float
    aim_x_m: float                   # aim point from the ramp
    angled_rad: float                # landing axis relative to the ship's centreline
    heading_rad: float               # the ship's true heading
    ramp_ship_m: np.ndarray          # (2,) ramp in the ship frame (x, y)
    span_m: float                    # wing span
    chord_m: float
    gear_b_m: np.ndarray             # (3, 3) tire contact points at full extension: nose, main left, main right
    gear_extended_m: np.ndarray      # (3,) strut top to axle, extended
    hook_pivot_b_m: np.ndarray       # (3,)
    hook_length_m: float
    hook_deployed_rad: float
    hook_point_b_m: np.ndarray       # (3,) deployed hook point
    beam_tan: float                  # the glide path's slope in the deck frame (the lens setting)
    alpha_on_speed_rad: float        # the approach's angle of attack (the AoA indexer's on-speed)
    purchase_rest_m: np.ndarray      # (n,) the ROM's lumped purchase-cable nodes along the unfolded below-deck line

    @staticmethod
    def from_config(cfg: Config) -> "Scene":
        from ..scenario.build import build_approach

        approach = build_approach(cfg)
        c, a, lg = cfg.carrier, cfg.aircraft, cfg.landing_gear
        g, h = a["gear"], a["hook"]
        ag = cfg.arresting_gear["pendant"]
        return Scene(
            wires_x_m=np.array(c["wires"]["distance_from_ramp_m"], dtype=float),
            sheave_half_span_m=0.5 * ag["sheave_span_m"],
            landing_length_m=c["deck"]["landing_area_length_m"], landing_width_m=c["deck"]["landing_area_width_m"],
            aim_x_m=c["approach"]["aim_point_from_ramp_m"], angled_rad=math.radians(c["deck"]["angled_deck_deg"]),
            heading_rad=math.radians(c["ship"]["heading_deg"]),
            ramp_ship_m=np.array([c["deck"]["ramp_x_m"], c["deck"]["ramp_y_m"]]),
            span_m=a["geometry"]["span_m"], chord_m=a["geometry"]["mean_chord_m"],
            gear_b_m=np.array([g["nose_m"], g["main_left_m"], g["main_right_m"]], dtype=float),
            gear_extended_m=np.array([lg["nose"]["extended_length_m"], lg["main"]["extended_length_m"],
                                      lg["main"]["extended_length_m"]]),
            hook_pivot_b_m=np.array(h["pivot_m"], dtype=float), hook_length_m=float(h["length_m"]),
            hook_deployed_rad=math.radians(h["deployed_angle_deg"]), hook_point_b_m=hook_point_body(h),
            beam_tan=float(approach.model.beam_tan), alpha_on_speed_rad=float(approach.law.alpha_cmd),
            purchase_rest_m=purchase_line_m(cfg.arresting_gear),
        )

    def hook_tip_b(self, theta_rad: np.ndarray) -> np.ndarray:
        """(n, 3) the hook's point in the body frame (FRD) at angles theta_rad below the aft axis."""
        th = np.asarray(theta_rad, dtype=float)
        return self.hook_pivot_b_m + self.hook_length_m * np.column_stack([-np.cos(th), np.zeros(len(th)), np.sin(th)])

    def ship_to_landing(self, xy_ship: np.ndarray) -> np.ndarray:
        """Deck points (n, 2) in the ship frame -> (n, 3) landing-area frame, on the deck."""
        d = np.asarray(xy_ship, dtype=float) - self.ramp_ship_m
        ca, sa = math.cos(self.angled_rad), math.sin(self.angled_rad)
        return np.column_stack([ca * d[:, 0] + sa * d[:, 1], -sa * d[:, 0] + ca * d[:, 1], np.zeros(len(d))])

    def wire_line(self, i: int) -> np.ndarray:
        """Wire i's pendant straight across the deck, sheave to sheave (3 points, landing-area frame)."""
        x, s = self.wires_x_m[i], self.sheave_half_span_m
        return np.array([[x, -s, -WIRE_HEIGHT_M], [x, 0.0, -WIRE_HEIGHT_M], [x, s, -WIRE_HEIGHT_M]])

    def sheaves(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        x, s = self.wires_x_m[i], self.sheave_half_span_m
        return np.array([x, -s, 0.0]), np.array([x, s, 0.0])

    def aircraft_outline_b(self) -> list[np.ndarray]:
        """The flying wing as line strips in the body frame (FRD): planform, centre body, fin-less."""
        b, c = 0.5 * self.span_m, self.chord_m
        nose_x, tail_x = self.gear_b_m[0, 0] + 2.5, -6.0
        planform = np.array([[nose_x, 0.0, 0.0], [0.3 * c, b, 0.0], [-0.8 * c, b, 0.0], [tail_x, 0.35 * b, 0.0],
                             [tail_x + 1.0, 0.0, 0.0], [tail_x, -0.35 * b, 0.0], [-0.8 * c, -b, 0.0],
                             [0.3 * c, -b, 0.0], [nose_x, 0.0, 0.0]])
        body = np.array([[nose_x, 0.0, 0.0], [1.0, 0.0, -1.0], [-4.0, 0.0, -0.8], [tail_x + 1.0, 0.0, 0.0]])
        return [planform, body]


def deck_outline_ship() -> np.ndarray:
    """A Nimitz-class flight deck's outline (ship frame x, y [m]), closed: the straight deck, the
    angled-deck sponson to port, the bow."""
    return np.array([[-150.0, -20.0], [-150.0, 20.0], [-60.0, 38.0], [120.0, 38.0], [165.0, 25.0], [183.0, 8.0],
                     [183.0, -12.0], [120.0, -20.0], [20.0, -20.0], [-40.0, -38.0], [-120.0, -38.0],
                     [-150.0, -20.0]])


def glide_path(scene: Scene) -> np.ndarray:
    """The ideal glide path: the beam from the aim point aft (landing-area frame, z down)."""
    r = np.linspace(0.0, GLIDE_PATH_RANGE_M, 2)
    return np.column_stack([scene.aim_x_m - r, np.zeros(2), -r * scene.beam_tan])


def log_static_scene(rec, scene: Scene) -> None:
    """The deck, its markings and wires, the glide path and the aircraft's outline (static)."""
    import rerun as rr

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    deck = scene.ship_to_landing(deck_outline_ship())
    rec.log("world/deck/outline", rr.LineStrips3D([to_view(deck)], colors=[[170, 170, 170]], radii=0.15), static=True)
    L, w = scene.landing_length_m, 0.5 * scene.landing_width_m
    area = np.array([[0.0, -w, 0.0], [L, -w, 0.0], [L, w, 0.0], [0.0, w, 0.0], [0.0, -w, 0.0]])
    rec.log("world/deck/landing_area", rr.LineStrips3D([to_view(area)], colors=[[240, 240, 240]], radii=0.12),
            static=True)
    dashes = [to_view(np.array([[x, 0.0, 0.0], [min(x + 6.0, L), 0.0, 0.0]])) for x in np.arange(0.0, L, 12.0)]
    rec.log("world/deck/centreline", rr.LineStrips3D(dashes, colors=[[250, 250, 120]], radii=0.1), static=True)
    rec.log("world/deck/ramp", rr.LineStrips3D([to_view(area[[0, 3]])], colors=[[255, 90, 60]], radii=0.25),
            static=True)
    rec.log("world/deck/aim_point", rr.Points3D([to_view([scene.aim_x_m, 0.0, 0.0])], colors=[[60, 220, 90]],
                                                radii=0.6), static=True)
    rec.log("world/glide_path", rr.LineStrips3D([to_view(glide_path(scene))], colors=[[60, 220, 90]],
                                                radii=0.08), static=True)
    for cue in ("meatball", "aoa_indexer"):
        rec.log(f"world/cues/{cue}", rr.Points3D.from_fields(radii=0.6), static=True)
    rec.log("world/aircraft/outline", rr.LineStrips3D([to_view(s) for s in scene.aircraft_outline_b()],
                                                      colors=[[90, 160, 255]], radii=0.06), static=True)


def blueprint():
    """The 3D scene (its camera following the aircraft) beside the time series and the event log."""
    import rerun.blueprint as rrb

    series = [rrb.TimeSeriesView(origin=f"/plots/{g}", name=g.replace("_", " ")) for g in PLOT_GROUPS]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="/world", name="deck",
                                           eye_controls=rrb.EyeControls3D(
                                               position=CHASE_EYE_M, look_target=(0.0, 0.0, 0.0),
                                               tracking_entity="/world/aircraft")),
                         rrb.TextLogView(origin="/events", name="events"), row_shares=[4, 1]),
            rrb.Grid(*series),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


# The time-series groups (entity /plots/<group>), each with its series' names, in the blueprint's order.
PLOT_GROUPS = {
    "hook_load_kN": ("hook load",),
    "cable_tension_kN": ("pendant port", "pendant starboard", "purchase port", "purchase starboard"),
    "gear_vertical_kN": ("nose", "main left", "main right"),
    "gear_lateral_kN": ("nose", "main left", "main right"),
    "strut_stroke_m": ("nose", "main left", "main right"),
    "buffer_hydraulic_kN": ("nose", "main left", "main right"),
    "airspeed_mps": ("airspeed",),
    "sink_rate_mps": ("sink rate",),
    "angle_of_attack_deg": ("angle of attack",),
    "attitude_deg": ("roll", "pitch", "yaw"),
    "controls_deg": ("elevator", "aileron", "rudder", "flap"),
    "throttle": ("throttle",),
    "deceleration_g": ("along the landing axis",),
    "glide_slope_deviation_deg": ("meatball: above the glide path +",),
    "lineup_deviation_m": ("starboard of the centreline +",),
    "aoa_indexer_deg": ("above on-speed + (slow)",),
    "wire_predicted": ("wire the hook would catch",),
    "loop_us": ("frame compute", "wake late"),
}
