"""Phase logic: level -> descent at glide-path capture -> threshold, or bolter past the landing area."""

import numpy as np

from hil.control.interface import N_OBS, OBS_HOOK_HEIGHT, OBS_RANGE
from hil.scenario.phases import PHASE_BOLTER, PHASE_DESCENT, PHASE_LEVEL, PHASE_THRESHOLD, update_phase

BEAM, LEVEL, THRESHOLD, LENGTH = 0.05, 60.0, 0.5, 220.0


def _obs(range_m, hook_height_m):
    obs = np.zeros(N_OBS)
    obs[OBS_RANGE], obs[OBS_HOOK_HEIGHT] = range_m, hook_height_m
    return obs


def _next(phase, range_m, height, x_from_ramp=-100.0, with_carrier=True):
    return update_phase(phase, _obs(range_m, height), x_from_ramp, BEAM, LEVEL, THRESHOLD, LENGTH, with_carrier)


def test_capture_threshold_and_bolter():
    assert _next(PHASE_LEVEL, 1300.0, 62.0) == PHASE_LEVEL        # glide path still above the level height
    assert _next(PHASE_LEVEL, 1100.0, 61.0) == PHASE_DESCENT      # 1100 x 0.05 = 55 m < 60 m: captured
    assert _next(PHASE_DESCENT, 20.0, 0.6, 50.0) == PHASE_DESCENT
    assert _next(PHASE_DESCENT, 10.0, 0.49, 60.0) == PHASE_THRESHOLD
    assert _next(PHASE_DESCENT, -160.0, 2.0, 230.0) == PHASE_BOLTER  # past the landing area, still high
    assert _next(PHASE_THRESHOLD, -160.0, 2.0, 230.0) == PHASE_THRESHOLD  # phases only move forward


def test_open_sea_has_no_phases():
    assert _next(PHASE_LEVEL, 10.0, 0.1, 300.0, with_carrier=False) == PHASE_LEVEL
