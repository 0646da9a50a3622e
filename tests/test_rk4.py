"""RK4 is fourth order: on a problem with a known solution the error falls 16-fold when dt halves."""

import math

import numpy as np
from numba import njit

from hil.integrators.rk4 import rk4_finish, rk4_stage


@njit(cache=True)
def _oscillator(t, x, omega, out):
    """x'' = -omega^2 x plus a time-dependent forcing cos(t): exercises the t argument too."""
    out[0] = x[1]
    out[1] = -omega * omega * x[0] + math.cos(t)


@njit(cache=True)
def _integrate(omega, dt, n):
    x = np.array([1.0, 0.0])
    k1, k2, k3, k4, xt = np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
    t = 0.0
    for _ in range(n):
        _oscillator(t, x, omega, k1)
        rk4_stage(x, k1, 0.5 * dt, xt)
        _oscillator(t + 0.5 * dt, xt, omega, k2)
        rk4_stage(x, k2, 0.5 * dt, xt)
        _oscillator(t + 0.5 * dt, xt, omega, k3)
        rk4_stage(x, k3, dt, xt)
        _oscillator(t + dt, xt, omega, k4)
        rk4_finish(x, k1, k2, k3, k4, dt)
        t += dt
    return x


def _exact(omega, t):
    # x'' + w^2 x = cos t, x(0) = 1, x'(0) = 0.
    a = 1.0 / (omega * omega - 1.0)
    return (1.0 - a) * math.cos(omega * t) + a * math.cos(t)


def test_rk4_is_fourth_order():
    omega, t_end = 2.0, 5.0
    errors = []
    for n in (100, 200, 400, 800):
        x = _integrate(omega, t_end / n, n)
        errors.append(abs(x[0] - _exact(omega, t_end)))
    ratios = [errors[i] / errors[i + 1] for i in range(3)]
    assert all(13.0 < r < 17.0 for r in ratios), ratios
    assert abs(ratios[-1] - 16.0) < 1.0, ratios  # asymptotically 2^4
