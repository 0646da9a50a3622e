"""Deck motion and air wake statistics match their configured RMS and periods over long samples."""

import math

import numpy as np
import pytest
from numba import njit

from hil.config import load_config
from hil.environment.air_wake import N_WAKE_STATE, air_wake_step, build_air_wake
from hil.environment.deck_motion import DOFS, build_deck_motion, deck_motion_step
from hil.environment.rng import seed_streams

CFG = load_config()


@njit(cache=True)
def _deck_series(model, x, rng, n, out):
    buf = np.zeros(12)
    for k in range(n):
        deck_motion_step(model, x, rng, 0, buf)
        out[k] = buf[:6]


def _zero_upcrossing_period(y, dt):
    up = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    return (up[-1] - up[0]) * dt / (len(up) - 1)


def test_deck_motion_rms_and_period():
    dt, n = 0.1, 2_000_000  # 200 000 s: many correlation times of every axis
    model = build_deck_motion(CFG.environment, dt)
    out = np.zeros((n, 6))
    _deck_series(model, np.zeros((6, 2)), seed_streams(7, 6), n, out)
    out = out[5000:]
    for i, name in enumerate(DOFS):
        p = CFG.environment["deck_motion"][name]
        rms = math.radians(p["rms"]) if i >= 3 else p["rms"]
        assert np.std(out[:, i]) == pytest.approx(rms, rel=0.05), name
        assert _zero_upcrossing_period(out[:, i], dt) == pytest.approx(p["period_s"], rel=0.05), name


def test_deck_motion_is_reproducible_and_seed_dependent():
    model = build_deck_motion(CFG.environment, 0.1)
    a, b, c = (np.zeros((1000, 6)) for _ in range(3))
    _deck_series(model, np.zeros((6, 2)), seed_streams(3, 6), 1000, a)
    _deck_series(model, np.zeros((6, 2)), seed_streams(3, 6), 1000, b)
    _deck_series(model, np.zeros((6, 2)), seed_streams(4, 6), 1000, c)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


@njit(cache=True)
def _wake_series(model, rng, x_m, airspeed, dt, n, out):
    state = np.zeros(N_WAKE_STATE)
    buf = np.zeros(3)
    for k in range(n):
        air_wake_step(model, state, rng, 0, x_m, airspeed, k * dt, dt, buf)
        out[k] = buf


def _only(component: str):
    env = CFG
    for c in ("free_air", "burble", "periodic", "random"):
        env = env.with_value("environment", f"air_wake.{c}", c == component)
    return build_air_wake(env.environment)


def _autocorr(y, lag):
    y = y - y.mean()
    return float(np.dot(y[:-lag], y[lag:]) / np.dot(y, y))


def test_free_air_turbulence_rms_and_correlation_time():
    model = _only("free_air")
    v, dt, n = 70.0, 0.01, 1_000_000
    out = np.zeros((n, 3))
    _wake_series(model, seed_streams(11, 6), -2000.0, v, dt, n, out)
    w = CFG.environment["air_wake"]
    for i, key in enumerate(("free_air_sigma_u_mps", "free_air_sigma_v_mps", "free_air_sigma_w_mps")):
        assert np.std(out[:, i]) == pytest.approx(w[key], rel=0.03)
    tau = w["free_air_scale_m"] / v
    assert _autocorr(out[:, 0], round(tau / dt)) == pytest.approx(math.exp(-1.0), abs=0.02)


def test_random_component_rms_follows_distance():
    model = _only("random")
    w = CFG.environment["air_wake"]
    wod = CFG.environment["wind_over_deck"]["speed_mps"]
    for x_m, sigma_ratio, tau in zip(w["random_x_m"], w["random_sigma_over_wod"], w["random_tau_s"]):
        n = max(400_000, int(4000 * tau / 0.01))  # 4000 correlation times
        out = np.zeros((n, 3))
        _wake_series(model, seed_streams(5, 6), x_m, 70.0, 0.01, n, out)
        assert np.std(out[:, 2]) == pytest.approx(sigma_ratio * wod, rel=0.06), x_m
        assert _autocorr(out[:, 2], round(tau / 0.01)) == pytest.approx(math.exp(-1.0), abs=0.04), x_m
    out = np.zeros((1000, 3))
    _wake_series(model, seed_streams(5, 6), w["random_x_m"][0] - 100.0, 70.0, 0.01, 1000, out)
    assert np.all(out == 0.0)  # outside the wake


def test_periodic_component_amplitude_and_period():
    model = _only("periodic")
    v, x_m, dt, n = 70.0, -300.0, 0.001, 200_000
    out = np.zeros((n, 3))
    _wake_series(model, seed_streams(1, 6), x_m, v, dt, n, out)
    w = CFG.environment["air_wake"]
    wod = CFG.environment["wind_over_deck"]["speed_mps"]
    amp_w = model.pitch_amplitude * wod * (w["periodic_w_coeffs"][0] + w["periodic_w_coeffs"][1] * x_m)
    assert np.max(np.abs(out[:, 2])) == pytest.approx(amp_w, rel=1e-3)
    omega = model.pitch_omega * (1.0 + (v - wod) / (0.85 * wod))
    assert _zero_upcrossing_period(out[:, 2], dt) == pytest.approx(2 * math.pi / omega, rel=1e-3)


def test_burble_matches_its_table():
    model = _only("burble")
    w = CFG.environment["air_wake"]
    wod = CFG.environment["wind_over_deck"]["speed_mps"]
    for x_m, u_ratio, w_ratio in zip(w["burble_x_m"], w["burble_u_over_wod"], w["burble_w_over_wod"]):
        out = np.zeros((2, 3))
        _wake_series(model, seed_streams(1, 6), x_m, 70.0, 0.01, 2, out)
        assert out[-1, 0] == pytest.approx(u_ratio * wod, abs=1e-12)
        assert out[-1, 2] == pytest.approx(w_ratio * wod, abs=1e-12)
