"""The frozen airframe model: parameters as numpy arrays, built once from configuration."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..config import Config
from ..config.files import COEFFICIENTS, CONTROL_AXES

D2R = math.pi / 180.0


class AeroModel(NamedTuple):
    grids: np.ndarray     # (6, nmax) rad: alpha, beta, elevator, aileron, rudder, flap (padded)
    grid_len: np.ndarray  # (6,) int64 length of each grid
    base: np.ndarray      # (6, na, nb) C0 per coefficient
    rate: np.ndarray      # (3, 6, na) derivatives per unit p b/2V, q c/2V, r b/2V
    control: np.ndarray   # (4, 6, na, nc) increments per control (padded to the longest grid)
    area: float                   # m^2
    chord: float                  # m
    span: float                   # m


class AirframeModel(NamedTuple):
    mass: float                # kg
    inertia: np.ndarray        # (3, 3) kg m^2, body axes
    inertia_inv: np.ndarray    # (3, 3)
    aero: AeroModel
    density: float             # kg/m^3
    thrust_mil: float          # N at throttle 1
    spool_tau: float           # s
    thrust_point: np.ndarray   # (3,) body m; thrust acts along body x
    aero_reference: np.ndarray  # (3,) body m: the point the aero tables' moments are about
    hook_point: np.ndarray     # (3,) body m, hook deployed
    gear_points: np.ndarray    # (3, 3) body m: nose, main left, main right
    surface_lo: np.ndarray     # (4,) rad: elevator, aileron, rudder, flap
    surface_hi: np.ndarray     # (4,) rad
    surface_rate: np.ndarray   # (4,) rad/s
    surface_tau: np.ndarray    # (4,) s
    throttle_lo: float
    throttle_hi: float


def build_aero(cfg: Config) -> AeroModel:
    a = cfg.aero
    grid = a["grid"]
    alpha = np.radians(grid["alpha_deg"])
    beta = np.radians(grid["beta_deg"])
    na, nb = alpha.size, beta.size
    base = np.array([a["base"][c]["values"] for c in COEFFICIENTS], dtype=np.float64)
    rate = np.array([[a[f"rate_{k}"][c] for c in COEFFICIENTS] for k in ("p", "q", "r")])
    rows = [alpha, beta] + [np.radians(grid[f"{ax}_deg"]) for ax in CONTROL_AXES]
    lens = np.array([r.size for r in rows], dtype=np.int64)
    grids = np.zeros((6, int(lens.max())))
    for i, r in enumerate(rows):
        grids[i, : r.size] = r
    nc = int(lens[2:].max())
    ctab = np.zeros((4, 6, na, nc))
    for j, ax in enumerate(CONTROL_AXES):
        for k, c in enumerate(COEFFICIENTS):
            t = np.array(a[ax][c]["values"])
            ctab[j, k, :, : t.shape[1]] = t
    geo = cfg.aircraft["geometry"]
    assert base.shape == (6, na, nb)
    return AeroModel(grids, lens, base, np.ascontiguousarray(rate), ctab,
                     geo["wing_area_m2"], geo["mean_chord_m"], geo["span_m"])


def hook_point_body(hook: dict) -> np.ndarray:
    """Hook point (body m) with the hook down at its deployed angle below the body x axis."""
    ang = hook["deployed_angle_deg"] * D2R
    return np.array(hook["pivot_m"]) + hook["length_m"] * np.array([-math.cos(ang), 0.0, math.sin(ang)])


def build_airframe(cfg: Config) -> AirframeModel:
    m = cfg.aircraft["mass"]
    inertia = np.array([
        [m["ixx_kg_m2"], 0.0, -m["ixz_kg_m2"]],
        [0.0, m["iyy_kg_m2"], 0.0],
        [-m["ixz_kg_m2"], 0.0, m["izz_kg_m2"]],
    ])
    s = cfg.control["surfaces"]
    lo = np.radians([s["elevator_deg"][0], s["aileron_deg"][0], s["rudder_deg"][0], s["flap_deg"][0]])
    hi = np.radians([s["elevator_deg"][1], s["aileron_deg"][1], s["rudder_deg"][1], s["flap_deg"][1]])
    rate = np.radians([s["elevator_rate_dps"], s["aileron_rate_dps"], s["rudder_rate_dps"], s["flap_rate_dps"]])
    tau = np.array([s["actuator_time_constant_s"]] * 3 + [s["flap_time_constant_s"]])
    g = cfg.aircraft["gear"]
    e = cfg.aircraft["engine"]
    return AirframeModel(
        mass=m["mass_kg"], inertia=inertia, inertia_inv=np.linalg.inv(inertia), aero=build_aero(cfg),
        density=cfg.environment["atmosphere"]["air_density_kg_m3"],
        thrust_mil=e["thrust_mil_N"], spool_tau=e["spool_time_constant_s"],
        thrust_point=np.array(e["thrust_point_m"]),
        aero_reference=np.array(cfg.aircraft["aero"]["moment_reference_m"], dtype=np.float64),
        hook_point=hook_point_body(cfg.aircraft["hook"]),
        gear_points=np.array([g["nose_m"], g["main_left_m"], g["main_right_m"]]),
        surface_lo=lo, surface_hi=hi, surface_rate=rate, surface_tau=tau,
        throttle_lo=s["throttle"][0], throttle_hi=s["throttle"][1],
    )


CG_POINTS = (("gear", "nose_m"), ("gear", "main_left_m"), ("gear", "main_right_m"), ("hook", "pivot_m"),
             ("engine", "thrust_point_m"), ("aero", "moment_reference_m"))


def with_cg_shift(cfg: Config, shift_m) -> Config:
    """cfg with the centre of gravity moved by shift_m (3,) [m, body frame FRD: + forward, right,
    down]: every body-frame point of the aircraft file (gears, hook pivot, thrust point, the aero
    moment reference) moves by -shift_m, since the body frame's origin is the CG. The inertia about
    the new CG is kept."""
    shift = np.asarray(shift_m, dtype=float)
    for table, key in CG_POINTS:
        moved = np.asarray(cfg.aircraft[table][key], dtype=float) - shift
        cfg = cfg.with_value("aircraft", f"{table}.{key}", [float(c) for c in moved])
    return cfg

