"""Sensors sampled from the plant's truth (hil/runtime/plant.py TRUTH), with white noise from seeded
streams (compiled, allocation-free): what the PX4 link sends as HIL_SENSOR and HIL_GPS.

IMU: specific force [m/s^2, body FRD; (0, 0, -9.81) at rest] and body rates [rad/s]; magnetometer:
the home point's earth field (NED, gauss) in the body frame; barometer: ISA static pressure [hPa]
at the altitude above the home point's, its pressure altitude [m] and temperature [degC];
differential pressure 1/2 rho V^2 [hPa] of the airspeed. GPS: latitude and longitude [deg] from
the NED position on a local tangent plane at the home point, altitude [m MSL], NED velocity [m/s].
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..environment.rng import next_normal, seed_streams
from .plant import TRUTH

IMU_CHANNELS = ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro", "xmag", "ymag", "zmag", "abs_pressure_hpa",
                "diff_pressure_hpa", "pressure_alt_m", "temperature_c")
GPS_CHANNELS = ("lat_deg", "lon_deg", "alt_m", "vn_mps", "ve_mps", "vd_mps", "eph_m", "epv_m")
N_IMU, N_GPS = len(IMU_CHANNELS), len(GPS_CHANNELS)
EARTH_RADIUS_M = 6378137.0
P0_PA, T0_K, LAPSE_K_PER_M, BARO_EXP = 101325.0, 288.15, 0.0065, 5.25588  # ISA sea level, troposphere
_N, _V, _Q, _W, _F, _AIR = TRUTH["north_m"], TRUTH["vn_mps"], TRUTH["qw"], TRUTH["p_rps"], TRUTH["fx_mps2"], \
    TRUTH["airspeed_mps"]


class SensorModel(NamedTuple):
    noise: np.ndarray        # (13,) per IMU_CHANNELS sample (accel, gyro, mag, baro, diff, 0, 0)
    gps_noise: np.ndarray    # (3,) horizontal, vertical [m], velocity [m/s]
    mag_ned: np.ndarray      # (3,) gauss
    home: np.ndarray         # (3,) latitude, longitude [deg], altitude [m MSL]
    density: float           # kg/m^3 (the airframe model's)


def build_sensors(hil: dict, density: float) -> tuple[SensorModel, np.ndarray]:
    """The sensor model of hil.toml's [sensors] and [home], and its random streams."""
    s, h = hil["sensors"], hil["home"]
    a, g, m = s["accel_noise_mps2"], s["gyro_noise_rps"], s["mag_noise_gauss"]
    noise = np.array([a, a, a, g, g, g, m, m, m, s["baro_noise_hpa"], s["diff_pressure_noise_hpa"], 0.0, 0.0])
    gps = np.array([s["gps_horizontal_noise_m"], s["gps_vertical_noise_m"], s["gps_velocity_noise_mps"]])
    model = SensorModel(noise, gps, np.array(h["mag_field_ned_gauss"], float),
                        np.array([h["latitude_deg"], h["longitude_deg"], h["altitude_m"]]), float(density))
    return model, seed_streams(s["seed"], 2)


@njit(cache=True, inline="always")
def isa_pressure_pa(altitude_m):
    return P0_PA * (1.0 - LAPSE_K_PER_M * altitude_m / T0_K) ** BARO_EXP


@njit(cache=True, error_model="numpy")
def imu_sample(sm, truth, rng, out):
    """IMU_CHANNELS from truth into out (13)."""
    w, x, y, z = truth[_Q], truth[_Q + 1], truth[_Q + 2], truth[_Q + 3]
    # R^T (body <- NED) applied to the earth field.
    r00, r01, r02 = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)
    r10, r11, r12 = 2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)
    r20, r21, r22 = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)
    mn, me, md = sm.mag_ned[0], sm.mag_ned[1], sm.mag_ned[2]
    for i in range(3):
        out[i] = truth[_F + i]
        out[3 + i] = truth[_W + i]
    out[6] = r00 * mn + r10 * me + r20 * md
    out[7] = r01 * mn + r11 * me + r21 * md
    out[8] = r02 * mn + r12 * me + r22 * md
    alt = sm.home[2] - truth[_N + 2]
    p = isa_pressure_pa(alt)
    out[9] = p / 100.0
    out[10] = 0.5 * sm.density * truth[_AIR] ** 2 / 100.0
    out[12] = T0_K - LAPSE_K_PER_M * alt - 273.15
    for i in range(11):
        out[i] += sm.noise[i] * next_normal(rng, 0)
    out[11] = T0_K / LAPSE_K_PER_M * (1.0 - (out[9] * 100.0 / P0_PA) ** (1.0 / BARO_EXP))  # of the noisy pressure


@njit(cache=True, error_model="numpy")
def gps_sample(sm, truth, rng, out):
    """GPS_CHANNELS from truth into out (8)."""
    lat0 = math.radians(sm.home[0])
    north = truth[_N] + sm.gps_noise[0] * next_normal(rng, 1)
    east = truth[_N + 1] + sm.gps_noise[0] * next_normal(rng, 1)
    out[0] = sm.home[0] + math.degrees(north / EARTH_RADIUS_M)
    out[1] = sm.home[1] + math.degrees(east / (EARTH_RADIUS_M * math.cos(lat0)))
    out[2] = sm.home[2] - truth[_N + 2] + sm.gps_noise[1] * next_normal(rng, 1)
    for i in range(3):
        out[3 + i] = truth[_V + i] + sm.gps_noise[2] * next_normal(rng, 1)
    out[6], out[7] = max(sm.gps_noise[0], 0.01), max(sm.gps_noise[1], 0.01)
