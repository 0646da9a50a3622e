"""Six-DoF deck motion of the carrier: surge, sway, heave [m] and roll, pitch, yaw [rad], each the
output of a resonant shaping filter driven by its own seeded white-noise stream (paper 2.4.2).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.linalg
from numba import njit

from .rng import next_normal
from .shaping_filter import resonant_discrete, resonant_gain

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
ANGULAR = (False, False, False, True, True, True)


class DeckMotionModel(NamedTuple):
    phi: np.ndarray    # (6, 2, 2) state transition per step
    chol: np.ndarray   # (6, 2, 2) noise factor per step
    gain: np.ndarray   # (6,) output gain (m or rad per unit state)
    omega: np.ndarray  # (6,) rad/s
    enabled: bool


def build_deck_motion(env: dict, dt: float) -> DeckMotionModel:
    dm = env["deck_motion"]
    phi, chol, gain, omega = np.empty((6, 2, 2)), np.empty((6, 2, 2)), np.empty(6), np.empty(6)
    for i, (name, angular) in enumerate(zip(DOFS, ANGULAR)):
        p = dm[name]
        w = 2.0 * math.pi / p["period_s"]
        sigma = math.radians(p["rms"]) if angular else p["rms"]
        phi[i], chol[i] = resonant_discrete(w, p["damping"], dt)
        gain[i], omega[i] = resonant_gain(sigma, w, p["damping"]), w
    return DeckMotionModel(phi, chol, gain, omega, dm["enabled"])


@njit(cache=True, inline="always")
def deck_motion_step(model, x, rng, stream0, out):
    """Advance the six filters one step. x: (6, 2) states; out: (12,) displacements then rates.

    Stream stream0 + i of rng drives degree of freedom i.
    """
    if not model.enabled:
        out[:] = 0.0
        return
    for i in range(6):
        n0 = next_normal(rng, stream0 + i)
        n1 = next_normal(rng, stream0 + i)
        p, c = model.phi[i], model.chol[i]
        a0 = p[0, 0] * x[i, 0] + p[0, 1] * x[i, 1] + c[0, 0] * n0 + c[0, 1] * n1
        a1 = p[1, 0] * x[i, 0] + p[1, 1] * x[i, 1] + c[1, 0] * n0 + c[1, 1] * n1
        x[i, 0], x[i, 1] = a0, a1
        out[i] = model.gain[i] * a0
        out[6 + i] = model.gain[i] * a1


def stationary_start(model: DeckMotionModel, normals: np.ndarray) -> np.ndarray:
    """Filter states (6, 2) drawn from the stationary distribution, so the motion does not start at
    rest. normals: (6, 2) standard normals."""
    x = np.zeros((6, 2))
    for i in range(6):
        phi, chol = model.phi[i], model.chol[i]
        cov = scipy.linalg.solve_discrete_lyapunov(phi, chol @ chol.T)  # P = Phi P Phi^T + Q
        x[i] = np.linalg.cholesky(cov) @ normals[i]
    return x
