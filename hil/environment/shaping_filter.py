"""Shaping filters driven by white noise, discretised exactly for a fixed step.

Second order, resonant: y = g x1 with x1'' + 2 zeta omega x1' + omega^2 x1 = w, w unit white noise
(two-sided PSD 1). The stationary variance of x1 is 1/(4 zeta omega^3), so g = sigma sqrt(4 zeta
omega^3) gives y the RMS sigma; y' = g x2 is continuous (the deck velocity enters the contact
models), which is why this low-pass form is used rather than K s/(s^2 + ...).
First order (Gauss-Markov): y' = -y/tau + sigma sqrt(2/tau) w, stationary RMS sigma.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numba import njit


def resonant_discrete(omega: float, zeta: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi, L): x_{k+1} = Phi x_k + L n_k, n_k ~ N(0, I), exact for unit white noise (Van Loan)."""
    a = np.array([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]])
    q = np.array([[0.0, 0.0], [0.0, 1.0]])
    m = np.zeros((4, 4))
    m[:2, :2], m[:2, 2:], m[2:, 2:] = -a, q, a.T
    e = scipy.linalg.expm(m * dt)
    phi = e[2:, 2:].T
    qd = phi @ e[:2, 2:]
    qd = 0.5 * (qd + qd.T)
    return phi, np.linalg.cholesky(qd + 1e-300 * np.eye(2))


def resonant_gain(sigma: float, omega: float, zeta: float) -> float:
    """Output gain g giving RMS sigma."""
    return sigma * math.sqrt(4.0 * zeta * omega ** 3)


@njit(cache=True, inline="always")
def gauss_markov_step(y, sigma, tau, dt, noise):
    """One exact step of the first-order process; noise ~ N(0, 1)."""
    a = math.exp(-dt / tau)
    return a * y + sigma * math.sqrt(1.0 - a * a) * noise
