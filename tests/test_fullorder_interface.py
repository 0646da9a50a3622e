"""Interface wrenches by component: they add up to the airframe's total, a gear at rest carries its
tire load, and a model can hold a subset of the parts."""

import numpy as np
import pytest

from fullorder.arrest import COL, GEAR_NAMES, ArrestRun, BodyState, build_model
from fullorder.interface import subset_model
from hil.airframe.model import build_airframe
from hil.config import load_config
from hil.scenario.arrest import FlightModelLoads, arrest_setup, handover_at_threshold

WRENCH = ("fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm")


@pytest.fixture(scope="module")
def cfg():
    return load_config()


def test_component_wrenches_add_up_to_the_airframes_ground_wrench(cfg):
    """Touchdown, nearly level (gears and hook on the deck): the gears' and the hook's wrenches on
    the airframe sum to the internal force at the airframe's node."""
    c = cfg.with_value("scenario", "arrest.time_limit_s", 0.2).with_value("scenario", "arrest.pitch_deg", 1.0).with_value(
        "scenario", "arrest.hook_height_m", 0.1)
    h = handover_at_threshold(c)
    run = ArrestRun(arrest_setup(c), h.pose, loads=FlightModelLoads(build_airframe(c), h, 1.0))
    res = run.run()
    total = sum(res.log[:, [COL[f"{p}_on_airframe_{q}"] for q in WRENCH]] for p in (*GEAR_NAMES, "hook"))
    d = run.built.model.dof[run.built.body]
    np.testing.assert_allclose(total[-1], -run.st.f_int[d], rtol=1e-12, atol=1e-6)
    assert res.log[:, COL["main_left_tire_N"]].max() > 1e4  # the gears did touch down


def test_a_gear_at_rest_carries_its_tire_load_to_the_airframe(cfg):
    """A main gear alone under a fixed airframe, its tire pressed into the deck: once settled, the
    vertical force on the airframe is the tire's normal force less the unsprung weight."""
    setup = arrest_setup(cfg.with_value("scenario", "arrest.time_limit_s", 0.6))
    contact = np.asarray(cfg.aircraft["gear"]["main_left_m"])
    pose = BodyState(np.array([40.0, 0.0, -contact[2] + 0.12]), np.zeros(3), np.eye(3), np.zeros(3))
    run = ArrestRun(setup, pose, airframe=lambda t, dt, w: pose, parts=("main_left",))
    res = run.run()
    row = res.log[-1]
    unsprung = cfg.landing_gear["main"]["unsprung_mass_kg"]
    normal = row[COL["main_left_tire_N"]]
    assert normal > 1e4
    assert row[COL["main_left_on_airframe_fz_N"]] == pytest.approx(-(normal - unsprung * 9.80665), rel=2e-3)
    assert abs(row[COL["main_left_on_airframe_fx_N"]]) < 1e-3 * normal


def test_models_hold_the_parts_asked_for(cfg):
    h = handover_at_threshold(cfg)
    built = build_model(arrest_setup(cfg), h.pose, 0, 0.0, True, parts=("nose",))
    assert set(built.gears) == {"nose"} and built.hook is None and built.wire is None
    assert set(built.probes) == {"nose"} and built.model.beams.length.size == 0
    with pytest.raises(ValueError, match="needs the hook"):
        build_model(arrest_setup(cfg), h.pose, 0, 0.0, True, parts=("wire",))
    with pytest.raises(ValueError, match="unknown model parts"):
        build_model(arrest_setup(cfg), h.pose, 0, 0.0, True, parts=("tailplane",))
    with pytest.raises(ValueError, match="unknown element sets"):
        subset_model(built.model, wings=[0])
