"""Rotation helpers (compiled): the exponential and logarithm maps of SO(3), 3x3 products."""

import math

from numba import njit


@njit(cache=True, inline="always")
def rot_exp(w0, w1, w2, out):
    """out = exp([w]x) (Rodrigues), rotation by the rotation vector w."""
    th2 = w0 * w0 + w1 * w1 + w2 * w2
    th = math.sqrt(th2)
    if th < 1e-8:
        a, b = 1.0 - th2 / 6.0, 0.5 - th2 / 24.0
    else:
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    out[0, 0] = 1.0 - b * (w1 * w1 + w2 * w2)
    out[1, 1] = 1.0 - b * (w0 * w0 + w2 * w2)
    out[2, 2] = 1.0 - b * (w0 * w0 + w1 * w1)
    out[0, 1] = -a * w2 + b * w0 * w1
    out[1, 0] = a * w2 + b * w0 * w1
    out[0, 2] = a * w1 + b * w0 * w2
    out[2, 0] = -a * w1 + b * w0 * w2
    out[1, 2] = -a * w0 + b * w1 * w2
    out[2, 1] = a * w0 + b * w1 * w2


@njit(cache=True, inline="always")
def rot_log(r, out):
    """out = rotation vector of the rotation matrix r (angle below pi)."""
    c = 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)
    c = min(1.0, max(-1.0, c))
    th = math.acos(c)
    s = math.sin(th)
    f = 0.5 if th < 1e-8 else 0.5 * th / s
    out[0] = f * (r[2, 1] - r[1, 2])
    out[1] = f * (r[0, 2] - r[2, 0])
    out[2] = f * (r[1, 0] - r[0, 1])


@njit(cache=True, inline="always")
def matmul3(a, b, out):
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@njit(cache=True, inline="always")
def matmul3_tn(a, b, out):
    """out = a^T b."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[0, i] * b[0, j] + a[1, i] * b[1, j] + a[2, i] * b[2, j]
