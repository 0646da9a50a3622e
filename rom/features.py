"""What a ground-load ROM sees and says: each component's interface features from the airframe's
state, and its outputs, shared by training and the real-time runtime (compiled).

Components: the three landing gears and the arrest (the hook with the arresting gear of the wire
ahead: they couple directly at the throat, so one ROM carries both). Frame: the full-order model's
landing-area frame (x along the landing axis from the ramp, y to starboard, z down, deck at z = 0).

Airframe state x (13): CG position [m] (0:3), CG velocity [m/s, frame] (3:6), attitude quaternion
body -> frame, scalar first (6:10; the caller passes its matrix R), body rates p, q, r [rad/s] (10:13):
the dataset's `airframe/state` layout.

Features (inputs), at the component's reference point r_b (body frame): for a gear, the tire's
contact point with the strut extended; for the arrest, the hook pivot.
- gear: depth of the point below the deck [m], its velocity (frame) [m/s], roll, pitch, yaw relative
  to the handover heading [rad], body rates [rad/s];
- arrest: the pivot's distance past the wire ahead [m], its lateral place and depth [m], its velocity
  [m/s], the same attitude and rates, the engine's weight setting [t], and the geometric payout of a
  rigid pendant caught at the throat (hook at its deployed angle) and its rate: each side's length
  from its deck sheave (at +-l0 on the wire's line) to the throat, in the deck plane, averaged, less
  l0 (zero short of the wire) [m, m/s].
The right main gear is the left one mirrored (y -> -y): one ROM serves both.

Outputs: the wrench on the airframe in the body frame (force [N], moment about the CG [N m]) and the
component's diagnostics.
"""

from __future__ import annotations

import numpy as np
from numba import njit

GEARS = ("nose", "main_left", "main_right")
COMPONENTS = (*GEARS, "arrest")
ROM_OF = {"nose": "nose", "main_left": "main", "main_right": "main", "arrest": "arrest"}  # component -> ROM
ROMS = ("nose", "main", "arrest")

WRENCH = ("fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm")
GEAR_INPUTS = ("depth_m", "vx_mps", "vy_mps", "vz_mps", "roll_rad", "pitch_rad", "yaw_rel_rad", "p_rps", "q_rps",
               "r_rps")
ARREST_INPUTS = ("past_wire_m", "y_m", "depth_m", "vx_mps", "vy_mps", "vz_mps", "roll_rad", "pitch_rad",
                 "yaw_rel_rad", "p_rps", "q_rps", "r_rps", "weight_setting_t", "payout_geo_m", "payout_rate_mps")
# Signs of ARREST_INPUTS in the mirror y -> -y, and the outputs' mirror: signs, then the port and
# starboard cable pairs swapped (training data augmentation).
ARREST_MIRROR_INPUTS = np.array([1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, -1.0, 1.0, -1.0, 1.0, 1.0, 1.0])
ARREST_MIRROR_OUTPUTS = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
ARREST_MIRROR_ORDER = np.array([0, 1, 2, 3, 4, 5, 6, 8, 7, 10, 9, 11, 12, 13, 14])
GEAR_DIAGNOSTICS = ("tire_N", "tire_long_N", "tire_lat_N", "stroke_m", "strut_N")
ARREST_DIAGNOSTICS = ("hook_load_N", "cable_left_N", "cable_right_N", "purchase_left_N", "purchase_right_N",
                      "payout_m", "hook_stress_Pa", "hook_pitch_rad", "point_height_m")
INPUTS = {"nose": GEAR_INPUTS, "main": GEAR_INPUTS, "arrest": ARREST_INPUTS}
OUTPUTS = {"nose": WRENCH + GEAR_DIAGNOSTICS, "main": WRENCH + GEAR_DIAGNOSTICS, "arrest": WRENCH + ARREST_DIAGNOSTICS}
# Outputs whose sign flips in the mirror y -> -y (fy, mx, mz, the tire's lateral force).
MIRROR_OUTPUTS = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0])
NO_MIRROR = np.ones(max(len(o) for o in OUTPUTS.values()))
FAR_PAST_WIRE_M = 150.0  # past-wire feature clamp [m], beyond any run-out; also "no wire ahead"


@njit(cache=True, error_model="numpy")
def euler_angles(r):
    """(roll, pitch, yaw) [rad] of the body -> frame matrix r (Z-Y-X)."""
    return (np.arctan2(r[2, 1], r[2, 2]), -np.arcsin(min(1.0, max(-1.0, r[2, 0]))), np.arctan2(r[1, 0], r[0, 0]))


@njit(cache=True, error_model="numpy")
def _point(x, r, point_b):
    """Position and velocity (frame) of the body point point_b: (px, py, pz, vx, vy, vz)."""
    dx = r[0, 0] * point_b[0] + r[0, 1] * point_b[1] + r[0, 2] * point_b[2]
    dy = r[1, 0] * point_b[0] + r[1, 1] * point_b[1] + r[1, 2] * point_b[2]
    dz = r[2, 0] * point_b[0] + r[2, 1] * point_b[1] + r[2, 2] * point_b[2]
    wx = r[0, 0] * x[10] + r[0, 1] * x[11] + r[0, 2] * x[12]  # angular velocity in the frame: R (p, q, r)
    wy = r[1, 0] * x[10] + r[1, 1] * x[11] + r[1, 2] * x[12]
    wz = r[2, 0] * x[10] + r[2, 1] * x[11] + r[2, 2] * x[12]
    return (x[0] + dx, x[1] + dy, x[2] + dz, x[3] + wy * dz - wz * dy, x[4] + wz * dx - wx * dz,
            x[5] + wx * dy - wy * dx)


@njit(cache=True, error_model="numpy")
def gear_features(x, r, point_b, yaw0, mirror, out):
    """GEAR_INPUTS of the gear whose extended contact point is point_b (body frame); mirror: the
    right main gear seen as a left one."""
    _, _, pz, vx, vy, vz = _point(x, r, point_b)
    roll, pitch, yaw = euler_angles(r)
    s = -1.0 if mirror else 1.0
    out[0], out[1], out[2], out[3] = pz, vx, s * vy, vz
    out[4], out[5], out[6] = s * roll, pitch, s * (yaw - yaw0)
    out[7], out[8], out[9] = s * x[10], x[11], s * x[12]


@njit(cache=True, error_model="numpy")
def arrest_features(x, r, pivot_b, throat_b, yaw0, x_wire, half_span_m, weight_setting_kg, out):
    """ARREST_INPUTS for the hook pivot pivot_b and throat throat_b (body frame), the wire ahead at
    x_wire [m] (nan: none) between sheaves half_span_m either side of the centreline."""
    px, py, pz, vx, vy, vz = _point(x, r, pivot_b)
    roll, pitch, yaw = euler_angles(r)
    out[0] = FAR_PAST_WIRE_M if np.isnan(x_wire) else min(px - x_wire, FAR_PAST_WIRE_M)
    out[1], out[2], out[3], out[4], out[5] = py, pz, vx, vy, vz
    out[6], out[7], out[8] = roll, pitch, yaw - yaw0
    out[9], out[10], out[11] = x[10], x[11], x[12]
    out[12] = weight_setting_kg / 1000.0
    out[13], out[14] = 0.0, 0.0
    tx, ty, _, tvx, tvy, _ = _point(x, r, throat_b)
    if not np.isnan(x_wire) and tx > x_wire:
        dx = tx - x_wire
        ll, lr = np.hypot(dx, ty + half_span_m), np.hypot(dx, ty - half_span_m)
        out[13] = 0.5 * (ll + lr) - half_span_m
        out[14] = 0.5 * ((dx * tvx + (ty + half_span_m) * tvy) / ll + (dx * tvx + (ty - half_span_m) * tvy) / lr)
