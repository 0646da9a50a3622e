"""Time integration verified on a linear oscillator: second-order convergence of Newmark, the period
elongation theory gives, no energy drift for average acceleration, and the amplitude decay that the
HHT-alpha / generalized-alpha amplification matrices predict; and the Newton step's linear solves."""

import math

import numpy as np
import pytest

from fullorder.integrators.generalized_alpha import generalized_alpha, hht, newmark
from fullorder.linalg import band_lu_solve, dense_lu_solve
from fullorder.model import E_KINETIC, E_STRAIN, ModelBuilder, new_state
from fullorder.solver import Solver

MASS, STIFF = 2.0, 800.0
OMEGA = math.sqrt(STIFF / MASS)  # 20 rad/s


def _oscillator(x0=0.1):
    b = ModelBuilder()
    n = b.add_node([1.0, 0.0, 0.0], mass=MASS)
    b.fix(n, (1, 2))
    b.add_spring(n, None, [-1.0, 1.0], [-STIFF, STIFF], anchor=[0.0, 0.0, 0.0])
    model = b.build()
    st = new_state(model)
    st.u[0] = x0
    return model, st


def _run(scheme, dt, t_end, x0=0.1):
    model, st = _oscillator(x0)
    s = Solver(model, dt, scheme, tol_u=1e-12, tol_r=1e-9)
    s.start(st)
    n = round(t_end / dt)
    h, e, _ = s.run(st, n, record_dofs=[0])
    return np.arange(n + 1) * dt, h[:, 0], e


def test_newmark_converges_at_second_order():
    errors = []
    for dt in (4e-3, 2e-3, 1e-3):
        t, x, _ = _run(newmark(), dt, 1.0)
        errors.append(abs(x[-1] - 0.1 * math.cos(OMEGA * 1.0)))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(3.7 < r < 4.3 for r in ratios), ratios


def _period(t, x):
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    tc = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])  # linear interpolation of crossings
    return (tc[-1] - tc[0]) / (len(tc) - 1)


def test_average_acceleration_period_elongation_and_no_energy_drift():
    dt = 0.01  # omega dt = 0.2
    t, x, e = _run(newmark(), dt, 20.0)
    expected = (2.0 * math.pi / OMEGA) * (OMEGA * dt / 2.0) / math.atan(OMEGA * dt / 2.0)
    assert _period(t, x) == pytest.approx(expected, rel=2e-4)
    assert _period(t, x) > 2.0 * math.pi / OMEGA * 1.003  # the elongation is real, not round-off
    total = e[:, E_KINETIC] + e[:, E_STRAIN]
    assert np.ptp(total) / total[0] < 1e-9


def _spectral_radius(scheme, w_dt):
    """Amplification matrix of the scheme on x'' + w^2 x = 0 (state x, v, a), built numerically."""
    am, af, beta, gamma = scheme.alpha_m, scheme.alpha_f, scheme.beta, scheme.gamma
    # Unknowns x1, v1, a1 from: (1-am) a1 + am a0 + w^2((1-af) x1 + af x0) = 0 (dt = 1, w -> w dt),
    # x1 = x0 + v0 + (1/2 - beta) a0 + beta a1, v1 = v0 + (1 - gamma) a0 + gamma a1.
    w2 = w_dt * w_dt
    lhs = np.array([[w2 * (1 - af), 0.0, 1 - am], [1.0, 0.0, -beta], [0.0, 1.0, -gamma]])
    rhs = np.array([[-w2 * af, 0.0, -am], [1.0, 1.0, 0.5 - beta], [0.0, 1.0, 1 - gamma]])
    amp = np.linalg.solve(lhs, rhs)
    return max(abs(np.linalg.eigvals(amp)))


@pytest.mark.parametrize("scheme", [hht(0.1), hht(0.3), generalized_alpha(0.8)], ids=["hht0.1", "hht0.3", "ga0.8"])
def test_numerical_damping_matches_the_amplification_matrix(scheme):
    dt = 0.02  # omega dt = 0.4: visible decay
    t, x, e = _run(scheme, dt, 10.0)
    total = e[:, E_KINETIC] + e[:, E_STRAIN]
    n = len(t) - 1
    rho = _spectral_radius(scheme, OMEGA * dt)
    # Energy is quadratic in the amplitude: it decays as rho^(2 n), apart from the oscillating
    # difference between the two energy forms, which we average over the last cycle.
    cycle = round(2 * math.pi / OMEGA / dt)
    measured = np.mean(total[-cycle:]) / np.mean(total[:cycle])
    expected = rho ** (2 * (n - cycle))
    assert expected < 0.99  # there is real damping to measure
    assert measured == pytest.approx(expected, rel=0.03)


def test_newmark_is_not_damped():
    assert _spectral_radius(newmark(), 0.4) == pytest.approx(1.0, abs=1e-12)
    assert _spectral_radius(generalized_alpha(1.0), 5.0) == pytest.approx(1.0, abs=1e-12)
    assert _spectral_radius(generalized_alpha(0.5), 1e4) == pytest.approx(0.5, abs=2e-3)


def test_band_and_dense_lu_solve_the_tangents_system_and_refuse_a_collapsed_pivot():
    """The Newton step's linear solve: the band storage's (the full-order model's) and the dense
    one's (a reduced model's) give numpy's solution of a diagonally dominant system, and say when a
    pivot collapses instead of dividing by it."""
    rng = np.random.default_rng(3)
    n, band = 12, 2
    a = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - band), min(n, i + band + 1)):
            a[i, j] = rng.normal()
        a[i, i] = 10.0 + rng.random()
    rhs = rng.normal(size=n)
    expected = np.linalg.solve(a, rhs)
    stored = np.zeros((2 * band + 1, n))
    for j in range(n):
        for i in range(max(0, j - band), min(n, j + band + 1)):
            stored[band + i - j, j] = a[i, j]
    x = rhs.copy()
    assert band_lu_solve(stored, band, x)
    np.testing.assert_allclose(x, expected, rtol=1e-12)
    dense = a + np.triu(rng.normal(size=(n, n)), band + 1)  # a full upper triangle: not banded
    x = rhs.copy()
    assert dense_lu_solve(dense.copy(), x)
    np.testing.assert_allclose(x, np.linalg.solve(dense, rhs), rtol=1e-12)
    singular = a.copy()
    singular[1] = singular[0] * (a[1, 0] / a[0, 0])  # row 1 a multiple of row 0: its pivot collapses
    assert not dense_lu_solve(singular, rhs.copy())
