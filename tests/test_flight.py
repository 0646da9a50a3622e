"""Trim and approach against the paper (3.2.1, 3.2.2)."""

import math

import numpy as np
import pytest

from hil.airframe.dynamics import airframe_derivative
from hil.airframe.model import build_airframe
from hil.airframe.rigid_body import N_STATE, QUAT, VEL
from hil.config import load_config
from hil.control.interface import CMD_THROTTLE
from hil.frames import euler_to_quat_py
from hil.scenario.build import solve_level_trim
from hil.scenario.runs import run_approach, run_trim

CFG = load_config()
CALM = CFG.with_value("environment", "air_wake.enabled", False).with_value("environment", "deck_motion.enabled", False)


def test_still_air_level_trim_holds():
    """Open loop, the trimmed commands keep steady level flight: 20 s of RK4 with constant controls."""
    af = build_airframe(CFG)
    v, alpha = 70.0, math.radians(11.5)
    cmd = solve_level_trim(af, v, alpha)
    x = np.zeros(N_STATE)
    x[VEL], x[VEL + 2] = v * math.cos(alpha), v * math.sin(alpha)
    x[QUAT:QUAT + 4] = euler_to_quat_py(0.0, alpha, 0.0)
    params = (af, cmd[:4].copy(), cmd[CMD_THROTTLE] * af.thrust_mil, np.zeros(3), np.zeros(6),
              np.zeros((3, 3)), np.zeros(6), np.zeros(6))
    k = [np.zeros(N_STATE) for _ in range(5)]
    from hil.airframe.dynamics import airframe_rk4_step

    x0 = x.copy()
    for _ in range(20000):
        airframe_rk4_step(0.0, x, 1e-3, params, tuple(k))
    assert abs(x[2] - x0[2]) < 0.05          # altitude within 5 cm after 20 s
    np.testing.assert_allclose(x[VEL:VEL + 3], x0[VEL:VEL + 3], atol=1e-3)
    np.testing.assert_allclose(x[QUAT:QUAT + 4], x0[QUAT:QUAT + 4], atol=1e-6)
    out = np.zeros(N_STATE)
    airframe_derivative(0.0, x, params, out)
    assert np.max(np.abs(out[3:])) < 1e-6


def test_trim_case_converges_within_20_s():
    s = run_trim(CALM).summary
    assert s["converged"] and s["t_converge_s"] < 20.0
    f = s["final"]
    assert abs(f["roll_deg"]) < 0.5
    assert max(abs(f["p_dps"]), abs(f["q_dps"]), abs(f["r_dps"])) < 0.2
    assert abs(f["climb_rate_mps"]) < 0.1
    assert f["airspeed_mps"] == pytest.approx(67.0, abs=0.5)


def test_calm_approach_matches_the_paper():
    s = run_approach(CALM).summary
    a = s["approach"]
    assert s["outcome"] == "threshold" and s["reached_threshold"]
    assert a["airspeed_mps"] == pytest.approx(70.0, abs=1.0)
    assert a["sink_rate_mps"] == pytest.approx(3.1, abs=0.3)
    assert a["glide_deg"] == pytest.approx(2.5, abs=0.2)
    assert a["aoa_deg"] == pytest.approx(11.5, abs=1.0)
    assert a["pitch_deg"] == pytest.approx(9.0, abs=1.0)
    assert s["hook_to_ramp_m"] == pytest.approx(0.5, abs=0.01)
    # The hook reaches the threshold on the centreline, a little short of the aim point (73 m), over the deck.
    assert 40.0 < s["threshold_x_from_ramp_m"] < 73.0
    assert abs(s["threshold_lateral_m"]) < 0.5
    assert s["ramp_clearance_m"] > 2.0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_approach_with_wake_and_deck_motion_reaches_threshold(seed):
    s = run_approach(CFG.with_value("environment", "seed", seed)).summary
    assert s["reached_threshold"]
    assert 0.0 < s["threshold_x_from_ramp_m"] < CFG.carrier["deck"]["landing_area_length_m"]  # over the deck
    assert abs(s["threshold_lateral_m"]) < 3.0


def test_environment_seed_makes_runs_reproducible():
    a = run_approach(CFG.with_value("environment", "seed", 5)).log
    b = run_approach(CFG.with_value("environment", "seed", 5)).log
    c = run_approach(CFG.with_value("environment", "seed", 6)).log
    assert np.array_equal(a, b)
    assert not np.array_equal(a[: min(len(a), len(c))], c[: min(len(a), len(c))])


def test_trim_is_found_where_a_table_kink_stalls_the_first_start():
    """13.8 t at 69.5 m/s, alpha 11.5 deg, 2.5 deg descent: fsolve stalls from the first start (a
    datagen landing case); the other starts find the trim, and it is a trim."""
    cfg = load_config()
    ratio = 13809.171287905414 / cfg.aircraft["mass"]["mass_kg"]
    for key in ("mass_kg", "ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2"):
        cfg = cfg.with_value("aircraft", f"mass.{key}", cfg.aircraft["mass"][key] * ratio)
    af = build_airframe(cfg)
    alpha, gamma = math.radians(11.5), math.radians(-2.5)
    cmd = solve_level_trim(af, 69.52129134852787, alpha, gamma)
    x = np.zeros(N_STATE)
    x[VEL], x[VEL + 2] = 69.52129134852787 * math.cos(alpha), 69.52129134852787 * math.sin(alpha)
    x[QUAT:QUAT + 4] = euler_to_quat_py(0.0, alpha + gamma, 0.0)
    out = np.zeros(N_STATE)
    surfaces = np.array([cmd[0], 0.0, 0.0, cmd[3]])
    airframe_derivative(0.0, x, (af, surfaces, cmd[CMD_THROTTLE] * af.thrust_mil, np.zeros(3), np.zeros(6),
                                 np.zeros((3, 3)), np.zeros(6), np.zeros(6)), out)
    assert abs(out[VEL]) < 1e-6 and abs(out[VEL + 2]) < 1e-6 and abs(out[11]) < 1e-6
