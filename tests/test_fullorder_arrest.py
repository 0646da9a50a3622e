"""The coupled full-order trap: handover, the paper's Table 5 case against MIL-STD-2066, energy,
left/right gear asymmetry in roll, monolithic against partitioned, and step-size convergence."""

import numpy as np
import pytest

from fullorder.arrest import ArrestRun
from hil.airframe.model import build_airframe
from hil.config import load_config
from hil.scenario.arrest import FlightModelLoads, arrest_setup, handover_at_threshold, run_trap


@pytest.fixture(scope="module")
def cfg():
    return load_config()


@pytest.fixture(scope="module")
def table5(cfg):
    """The Table 5 case: 14 000 kg at 63.7 m/s, centred, from the threshold."""
    return run_trap(cfg, handover_at_threshold(cfg))


def test_handover_puts_the_airframe_exactly_in_the_full_order_model(cfg):
    h = handover_at_threshold(cfg)
    run = ArrestRun(arrest_setup(cfg), h.pose, loads=FlightModelLoads(build_airframe(cfg), h, 1.0))
    b = run.body_state()
    np.testing.assert_allclose(b.position, h.pose.position, atol=1e-12)
    np.testing.assert_allclose(b.velocity, h.pose.velocity, atol=1e-12)
    np.testing.assert_allclose(b.attitude, h.pose.attitude, atol=1e-12)
    # Every airframe-attached node moves rigidly with it.
    m = run.built.model
    hook = run.built.hook.point
    expect = h.pose.velocity + np.cross(h.pose.angular_velocity, m.x0[hook] - h.pose.position)
    np.testing.assert_allclose(run.st.v[m.dof[hook, :3]], expect, atol=1e-12)


def test_free_flight_before_touchdown_matches_the_rk4_flight_model(cfg):
    """Above the deck (no contact yet) the Newmark airframe and the flight model's RK4 fly the same
    path under the same aerodynamic and thrust loads."""
    h = handover_at_threshold(cfg.with_value("scenario", "arrest.hook_height_m", 3.0))
    af = build_airframe(cfg)
    mono = ArrestRun(arrest_setup(cfg), h.pose, loads=FlightModelLoads(af, h, 1.0))
    rk4 = FlightModelLoads(af, h, 1.0)
    dt = mono.dt
    user = np.zeros(mono.built.model.n_dof)
    d = mono.built.model.dof[mono.built.body]
    for _ in range(500):  # 0.1 s
        f, m = mono.loads(mono.st.t[0], mono.body_state())
        user[d[:3]], user[d[3:]] = f, m
        mono.solver.step(mono.st, user)
        rk = rk4.step(mono.st.t[0] - dt, dt, np.zeros(6))
    b = mono.body_state()
    assert np.linalg.norm(b.position - rk.position) < 2e-4
    assert np.linalg.norm(b.velocity - rk.velocity) < 2e-3


def test_table5_peak_load_and_stopping_distance_match_mil_std_2066(table5):
    """MIL-STD-2066 gives 563 kN and 69 m for this case. Its forcing functions are rigid-body load
    shapes, so the peak compared is the hook load's 10 Hz low-pass; the raw peak, with the cable's
    wave content, is held to the same 10 %."""
    s = table5.summary
    assert s["engaged"] and s["outcome"] == "stopped"
    assert s["peak_hook_load_10hz_kN"] == pytest.approx(563.0, rel=0.10)
    assert s["peak_hook_load_kN"] == pytest.approx(563.0, rel=0.10)
    assert s["stopping_distance_m"] == pytest.approx(69.0, rel=0.10)


def test_the_quasi_static_hook_stress_takes_every_steps_end_forces_where_a_10_ms_sample_aliases(cfg):
    """Through the catch (the Table 5 case to 0.3 s after it) the summary's quasi-static hook stress
    is that of the hook beams' end forces at every step; sampled every 10 ms, as the datasets'
    snapshots are, the hook's ringing at hundreds of hertz aliases into the 10 Hz band and moves it
    by more than 5 % with the sampling's phase."""
    from fullorder.arrest import quasi_static_stress_MPa
    from fullorder.model import beam_subset

    short = cfg.with_value("scenario", "arrest.time_limit_s", 0.95)
    h = handover_at_threshold(short)
    run = ArrestRun(arrest_setup(short), h.pose, loads=FlightModelLoads(build_airframe(short), h, 1.0),
                    snapshot_interval_s=arrest_setup(short).arrest["dt_s"])
    res = run.run()
    assert res.summary["engaged"] and res.summary["t_engage_s"] < 0.7
    seg = res.snapshots[0]
    order = run.built.hook_beams
    beams = beam_subset(run.built.model.beams, order)
    ends = np.ascontiguousarray(seg.arrays["beam_force"][1:][:, order])  # after each step (row 0: before the first)
    dt = run.dt
    every_step = quasi_static_stress_MPa(beams, ends, dt)
    assert res.summary["max_hook_stress_quasi_static_MPa"] == pytest.approx(every_step, rel=1e-9)
    k = int(round(0.01 / dt))
    sampled = [quasi_static_stress_MPa(beams, np.ascontiguousarray(ends[off::k]), k * dt) for off in range(0, k, 10)]
    assert (max(sampled) - min(sampled)) / every_step > 0.05
    assert min(sampled) > every_step  # here every phase reads high: 427-459 against 404 MPa


def test_trap_energy_balances(table5):
    """Kinetic energy at engagement + work of thrust, aero and gravity = dissipated (engine, dampers,
    tires, friction) + what remains stored and moving, within 2 %."""
    assert abs(table5.summary["energy_balance_error"]) < 0.02


@pytest.mark.slow
def test_roll_at_engagement_loads_the_lower_main_gear_more(cfg):
    """Paper 3.2.3: rolled 0.3 deg at engagement, the left main gear takes more load than the right
    (left wing down is a negative roll angle in the body frame FRD)."""
    rolled = cfg.with_value("scenario", "arrest.roll_deg", -0.3)
    s = run_trap(rolled, handover_at_threshold(rolled)).summary
    assert s["peak_mlg_left_kN"] > s["peak_mlg_right_kN"]


@pytest.mark.slow
def test_monolithic_and_partitioned_agree(cfg, table5):
    part = run_trap(cfg, handover_at_threshold(cfg), partitioned=True).summary
    mono = table5.summary
    assert part["peak_hook_load_kN"] == pytest.approx(mono["peak_hook_load_kN"], rel=0.01)
    assert part["stopping_distance_m"] == pytest.approx(mono["stopping_distance_m"], rel=0.01)


@pytest.mark.slow
def test_halving_the_newmark_step_changes_peak_load_and_distance_by_under_1_percent(cfg, table5):
    fine = cfg.with_value("scenario", "arrest.dt_s", 0.5 * cfg.scenario["arrest"]["dt_s"])
    s = run_trap(fine, handover_at_threshold(fine)).summary
    assert s["peak_hook_load_kN"] == pytest.approx(table5.summary["peak_hook_load_kN"], rel=0.01)
    assert s["stopping_distance_m"] == pytest.approx(table5.summary["stopping_distance_m"], rel=0.01)


def test_trap_figures_are_written(table5, tmp_path):
    from hil.plots import nondimensional_load, trap_figures

    paths = trap_figures(table5.log, 0.0, table5.summary, None, tmp_path)
    assert [p.name for p in paths] == ["trap_fig12.png", "trap_fig15.png", "trap_fig10.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
    d_n, l_n = nondimensional_load(table5.log, 0.0, table5.summary)
    assert d_n[0] == 0.0 and d_n[-1] == pytest.approx(1.0, abs=0.02)  # x / R runs to the stop
