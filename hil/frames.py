"""Frames and rotations (compiled). NED earth frame, FRD body frame, quaternions scalar-first.

A quaternion q = (w, x, y, z) rotates body-frame vectors into the earth frame: v_n = R(q) v_b.
Euler angles are the aerospace z-y-x sequence (yaw psi, pitch theta, roll phi), radians.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def quat_to_dcm(q, i0, out):
    """Write R(q) (body -> earth) into the 3x3 array `out`; the quaternion is q[i0:i0 + 4]."""
    w, x, y, z = q[i0], q[i0 + 1], q[i0 + 2], q[i0 + 3]
    out[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[0, 1] = 2.0 * (x * y - w * z)
    out[0, 2] = 2.0 * (x * z + w * y)
    out[1, 0] = 2.0 * (x * y + w * z)
    out[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[1, 2] = 2.0 * (y * z - w * x)
    out[2, 0] = 2.0 * (x * z - w * y)
    out[2, 1] = 2.0 * (y * z + w * x)
    out[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True, inline="always")
def euler_to_quat(phi, theta, psi, out):
    """Write the quaternion of (roll phi, pitch theta, yaw psi) into `out` (4)."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    out[0] = cr * cp * cy + sr * sp * sy
    out[1] = sr * cp * cy - cr * sp * sy
    out[2] = cr * sp * cy + sr * cp * sy
    out[3] = cr * cp * sy - sr * sp * cy


@njit(cache=True, inline="always")
def quat_to_euler(q, i0):
    """(roll, pitch, yaw) in rad of the quaternion q[i0:i0 + 4]."""
    w, x, y, z = q[i0], q[i0 + 1], q[i0 + 2], q[i0 + 3]
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    s = min(1.0, max(-1.0, s))
    theta = math.asin(s)
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


@njit(cache=True, inline="always")
def normalize_quat(q, i0):
    """Scale q[i0:i0 + 4] to unit norm, in place."""
    n = math.sqrt(q[i0] ** 2 + q[i0 + 1] ** 2 + q[i0 + 2] ** 2 + q[i0 + 3] ** 2)
    for i in range(4):
        q[i0 + i] /= n


def euler_to_quat_py(phi: float, theta: float, psi: float) -> np.ndarray:
    q = np.empty(4)
    euler_to_quat(phi, theta, psi, q)
    return q


@njit(cache=True, inline="always")
def dcm_to_quat(r, out):
    """Write the unit quaternion (w, x, y, z) of the rotation matrix r into out (Shepperd's method:
    the largest of the four squares first, so no division by a small number)."""
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    if tr >= r[0, 0] and tr >= r[1, 1] and tr >= r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + tr)
        out[0], out[1], out[2], out[3] = 0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s
    elif r[0, 0] >= r[1, 1] and r[0, 0] >= r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        out[0], out[1], out[2], out[3] = (r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] >= r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        out[0], out[1], out[2], out[3] = (r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        out[0], out[1], out[2], out[3] = (r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s
    if out[0] < 0.0:
        for i in range(4):
            out[i] = -out[i]
