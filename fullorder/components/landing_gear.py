"""A landing gear on the airframe: oleo-pneumatic strut from the airframe body to the axle (unsprung
mass), tire with spin-up against the deck (elements/strut.py, elements/tire.py).

Placed from the tire's contact point with the strut fully extended (body frame), the strut axis
along body z: axle = contact - R z_b, strut top = axle - L_ext z_b. Positions are built in the
frame of the model (the airframe's pose R0, x_cg given).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import ModelBuilder


@dataclass(frozen=True)
class LandingGearParts:
    axle: int
    strut: int
    tire: int


def add_landing_gear(b: ModelBuilder, body: int, gear: dict, strut: dict, contact_body_m, x_cg, r0) -> LandingGearParts:
    """Add one gear (gear: a landing_gear.toml [main] or [nose] table, strut: its [strut] table) with
    its tire contact point at contact_body_m (body frame) on the airframe at x_cg with attitude r0."""
    z_b = np.array([0.0, 0.0, 1.0])
    axle_b = np.asarray(contact_body_m, float) - gear["tire_radius_m"] * z_b
    top_b = axle_b - gear["extended_length_m"] * z_b
    to_frame = lambda p: np.asarray(x_cg) + r0 @ p  # noqa: E731
    axle = b.add_node(to_frame(axle_b), 3, gear["unsprung_mass_kg"])
    h0 = gear["gas_volume_m3"] / gear["gas_area_m2"]
    s = b.add_strut(body, axle, to_frame(top_b), gear["stroke_m"], gear["gas_pressure_Pa"] * gear["gas_area_m2"],
                    h0, gear["gas_exponent"], gear["oil_stroke_m"], gear["oil_coefficient_N_s2_m2"],
                    rebound_ratio=gear["rebound_ratio"], seal_friction=gear["seal_friction_N"],
                    bearing_friction=gear["bearing_friction"], friction_velocity=0.02,
                    lateral_stiffness=strut["lateral_stiffness_N_m"], lateral_damping=strut["lateral_damping_N_s_m"],
                    stop_stiffness=strut["stop_stiffness_N_m"])
    t = b.add_tire(axle, gear["tire_radius_m"], gear["wheel_inertia_kg_m2"], gear["tire_deflection_m"],
                   gear["tire_force_N"], damping=gear["tire_damping_N_s_m"], damping_onset=0.01,
                   friction=gear["friction"], slip_velocity=gear["slip_velocity_mps"], roll_axis=r0 @ np.array([1.0, 0, 0]))
    return LandingGearParts(axle, s, t)
