"""Carrier air wake, MIL-F-8785C 3.7.5 structure (physics.md 3): free-air turbulence, steady burble,
periodic (ship-pitch driven) and random components, scaled with the wind over deck.

Components in the landing-axis frame: u positive adds headwind, v positive toward starboard, w
positive upward. X [m] is the aircraft's distance from the ship's centre of mass along the landing
axis, negative aft. The wake state (7,) holds three unit free-air processes, three unit random
processes and the periodic phase P.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .rng import next_normal
from .shaping_filter import gauss_markov_step

N_WAKE_STATE = 7
N_WAKE_STREAMS = 6


class AirWakeModel(NamedTuple):
    gains: np.ndarray          # (4,) 1 or 0 for free air, burble, periodic, random (0 all if disabled)
    sigma_free: np.ndarray     # (3,) m/s
    scale_free: float          # m
    burble_x: np.ndarray
    burble_u: np.ndarray       # ratio of Vwod
    burble_w: np.ndarray
    periodic_u: np.ndarray     # (2,) a + b X
    periodic_w: np.ndarray
    periodic_range: float      # m
    pitch_amplitude: float     # rad, theta_s
    pitch_omega: float         # rad/s
    random_x: np.ndarray
    random_sigma: np.ndarray   # ratio of Vwod
    random_tau: np.ndarray     # s
    wod: float                 # m/s


def build_air_wake(env: dict) -> AirWakeModel:
    w = env["air_wake"]
    on = 1.0 if w["enabled"] else 0.0
    gains = on * np.array([float(w[k]) for k in ("free_air", "burble", "periodic", "random")])
    pitch = env["deck_motion"]["pitch"]
    amp = math.sqrt(2.0) * math.radians(pitch["rms"]) if env["deck_motion"]["enabled"] else 0.0
    return AirWakeModel(
        gains=gains,
        sigma_free=np.array([w["free_air_sigma_u_mps"], w["free_air_sigma_v_mps"], w["free_air_sigma_w_mps"]]),
        scale_free=w["free_air_scale_m"],
        burble_x=np.array(w["burble_x_m"]), burble_u=np.array(w["burble_u_over_wod"]),
        burble_w=np.array(w["burble_w_over_wod"]),
        periodic_u=np.array(w["periodic_u_coeffs"]), periodic_w=np.array(w["periodic_w_coeffs"]),
        periodic_range=w["periodic_range_m"], pitch_amplitude=amp,
        pitch_omega=2.0 * math.pi / pitch["period_s"],
        random_x=np.array(w["random_x_m"]), random_sigma=np.array(w["random_sigma_over_wod"]),
        random_tau=np.array(w["random_tau_s"]), wod=env["wind_over_deck"]["speed_mps"],
    )


@njit(cache=True, inline="always")
def _interp(xs, ys, x):
    n = xs.shape[0]
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    i = 0
    while xs[i + 1] < x:
        i += 1
    w = (x - xs[i]) / (xs[i + 1] - xs[i])
    return (1.0 - w) * ys[i] + w * ys[i + 1]


@njit(cache=True, inline="always")
def air_wake_step(model, state, rng, stream0, x_m, airspeed, t, dt, out):
    """Advance the wake processes one step and write (u, v, w) [m/s] into out."""
    g = model.gains
    # 1. Free-air turbulence: unit Gauss-Markov processes with correlation time L/V.
    tau_free = model.scale_free / max(airspeed, 1.0)
    for i in range(3):
        state[i] = gauss_markov_step(state[i], 1.0, tau_free, dt, next_normal(rng, stream0 + i))
    u = g[0] * model.sigma_free[0] * state[0]
    v = g[0] * model.sigma_free[1] * state[1]
    w = g[0] * model.sigma_free[2] * state[2]
    in_wake = x_m >= model.burble_x[0]
    # 2. Steady burble.
    if in_wake:
        u += g[1] * model.wod * _interp(model.burble_x, model.burble_u, x_m)
        w += g[1] * model.wod * _interp(model.burble_x, model.burble_w, x_m)
    # 3. Periodic, driven by the ship's pitch.
    if model.wod > 0.5 and x_m >= -model.periodic_range:
        conv = 0.85 * model.wod
        arg = (model.pitch_omega * t * (1.0 + (airspeed - model.wod) / conv)
               + model.pitch_omega * x_m / conv + state[6])
        c = math.cos(arg) * model.pitch_amplitude * model.wod * g[2]
        u += c * max(0.0, model.periodic_u[0] + model.periodic_u[1] * x_m)
        w += c * max(0.0, model.periodic_w[0] + model.periodic_w[1] * x_m)
    # 4. Random: unit processes with tau(X), scaled by sigma(X) inside the wake only.
    tau = _interp(model.random_x, model.random_tau, x_m)
    for i in range(3):
        state[3 + i] = gauss_markov_step(state[3 + i], 1.0, tau, dt, next_normal(rng, stream0 + 3 + i))
    if x_m >= model.random_x[0]:
        s = g[3] * model.wod * _interp(model.random_x, model.random_sigma, x_m)
        u += s * state[3]
        v += s * state[4]
        w += s * state[5]
    out[0], out[1], out[2] = u, v, w
