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


@njit(cache=True, inline="always")
def rot_tangent(w0, w1, w2, out):
    """Tangent operator T(w) of the exponential map: d exp(w) = [T(w) dw]x exp(w), so a derivative taken
    with respect to a spatial rotation increment becomes one with respect to the rotation vector w
    when multiplied on the right by T(w): T = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2."""
    t2 = w0 * w0 + w1 * w1 + w2 * w2
    t = math.sqrt(t2)
    if t < 1e-6:
        a, b = 0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0
    else:
        a, b = (1.0 - math.cos(t)) / t2, (t - math.sin(t)) / (t2 * t)
    k = ((0.0, -w2, w1), (w2, 0.0, -w0), (-w1, w0, 0.0))
    for i in range(3):
        for j in range(3):
            kk = k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j]
            out[i, j] = (1.0 if i == j else 0.0) + a * k[i][j] + b * kk
