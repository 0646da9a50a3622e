"""The carrier: steaming ship with deck motion, flight-deck geometry and wind over deck.

Frames: earth NED; ship frame at the ship's centre of mass (x bow, y starboard, z down), moving with
it; landing-area frame with its origin on the deck at the ramp (the landing-area centreline at the
deck's aft edge), x along the landing axis (angled deck), y to starboard, z down normal to the deck.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..frames import euler_to_quat, quat_to_dcm


class CarrierModel(NamedTuple):
    speed: float              # m/s along the heading
    heading: float            # rad, true heading of the ship's centreline
    start: np.ndarray         # (3,) NED m of the centre of mass at t = 0
    deck_height: float        # m, flight deck above the centre of mass
    ramp: np.ndarray          # (3,) ship frame m: landing-area origin on the deck
    angled: float             # rad, landing axis relative to the ship's centreline
    aim_from_ramp: float      # m along the landing axis
    wires: np.ndarray         # (n,) m from the ramp along the landing axis
    landing_length: float     # m, length of the landing area from the ramp
    ambient_wind: np.ndarray  # (3,) NED m/s: the air's velocity over the earth
    wod: float                # m/s, wind over deck speed
    wod_along_axis: float     # m/s, wind-over-deck component blowing down the landing axis


def wind_vectors(ship: dict, wod: dict) -> tuple[np.ndarray, float]:
    """Ambient air velocity (NED) and wind-over-deck component along the landing axis.

    The relative wind comes from `angle_deg` off the bow at `speed_mps`; the ambient air velocity is
    the ship's velocity plus the relative air velocity.
    """
    psi = math.radians(ship["ship"]["heading_deg"])
    v_ship = ship["ship"]["steaming_speed_mps"] * np.array([math.cos(psi), math.sin(psi), 0.0])
    from_dir = psi + math.radians(wod["angle_deg"])
    rel_air = -wod["speed_mps"] * np.array([math.cos(from_dir), math.sin(from_dir), 0.0])
    along = wod["speed_mps"] * math.cos(math.radians(wod["angle_deg"] - ship["deck"]["angled_deck_deg"]))
    return v_ship + rel_air, along


def build_carrier(carrier: dict, env: dict) -> CarrierModel:
    s, d = carrier["ship"], carrier["deck"]
    wind, along = wind_vectors(carrier, env["wind_over_deck"])
    return CarrierModel(
        speed=s["steaming_speed_mps"], heading=math.radians(s["heading_deg"]),
        start=np.array([s["start_north_m"], s["start_east_m"], 0.0]),
        deck_height=d["height_above_cg_m"],
        ramp=np.array([d["ramp_x_m"], d["ramp_y_m"], -d["height_above_cg_m"]]),
        angled=math.radians(d["angled_deck_deg"]),
        aim_from_ramp=carrier["approach"]["aim_point_from_ramp_m"],
        wires=np.array(carrier["wires"]["distance_from_ramp_m"]),
        landing_length=d["landing_area_length_m"],
        ambient_wind=wind, wod=env["wind_over_deck"]["speed_mps"], wod_along_axis=along,
    )


def beam_angle(airspeed: float, glide_air_rad: float, wod_along_axis: float) -> float:
    """Deck-frame glide-path angle [rad] that gives the air-mass glide angle at this airspeed
    (the lens setting for the wind over deck)."""
    return math.atan2(airspeed * math.sin(glide_air_rad), airspeed * math.cos(glide_air_rad) - wod_along_axis)


@njit(cache=True, inline="always")
def ship_kinematics(model, motion, t, pos, vel, omega, dcm, quat):
    """Ship centre-of-mass position and velocity (NED), angular velocity (NED, small-angle) and
    attitude (dcm ship -> NED, quat scratch) at time t. motion: (12,) deck-motion displacements then
    rates (surge, sway, heave, roll, pitch, yaw)."""
    ch, sh = math.cos(model.heading), math.sin(model.heading)
    # Surge and sway along and across the mean heading; heave positive down.
    pos[0] = model.start[0] + model.speed * t * ch + motion[0] * ch - motion[1] * sh
    pos[1] = model.start[1] + model.speed * t * sh + motion[0] * sh + motion[1] * ch
    pos[2] = model.start[2] + motion[2]
    vel[0] = model.speed * ch + motion[6] * ch - motion[7] * sh
    vel[1] = model.speed * sh + motion[6] * sh + motion[7] * ch
    vel[2] = motion[8]
    omega[0] = motion[9] * ch - motion[10] * sh
    omega[1] = motion[9] * sh + motion[10] * ch
    omega[2] = motion[11]
    euler_to_quat(motion[3], motion[4], model.heading + motion[5], quat)
    quat_to_dcm(quat, 0, dcm)


@njit(cache=True, inline="always")
def landing_frame_point(model, ship_pos, ship_dcm, n, e, d):
    """(x along the landing axis from the ramp, y to starboard, height above the deck) of the point
    at (n, e, d) NED."""
    rel0 = n - ship_pos[0]
    rel1 = e - ship_pos[1]
    rel2 = d - ship_pos[2]
    xs = ship_dcm[0, 0] * rel0 + ship_dcm[1, 0] * rel1 + ship_dcm[2, 0] * rel2 - model.ramp[0]
    ys = ship_dcm[0, 1] * rel0 + ship_dcm[1, 1] * rel1 + ship_dcm[2, 1] * rel2 - model.ramp[1]
    zs = ship_dcm[0, 2] * rel0 + ship_dcm[1, 2] * rel1 + ship_dcm[2, 2] * rel2 - model.ramp[2]
    ca, sa = math.cos(model.angled), math.sin(model.angled)
    return ca * xs + sa * ys, -sa * xs + ca * ys, -zs
