"""Scenario phases: level flight -> descent on the glide path -> engagement threshold -> ground.

The airborne phases end when the hook's height above the deck reaches the engagement threshold
(paper 3.1: 0.5 m). From there a ground-loads backend takes over (PHASE_GROUND) through the
airframe's external-wrench seam; without one the run ends at the threshold. A hook that passes the
end of the landing area still above the threshold is a bolter, which also ends the approach.
"""

from numba import njit

from ..control.interface import OBS_HOOK_HEIGHT, OBS_RANGE

PHASE_LEVEL, PHASE_DESCENT, PHASE_THRESHOLD, PHASE_GROUND, PHASE_STOPPED, PHASE_BOLTER = 0, 1, 2, 3, 4, 5
PHASE_NAMES = ("level", "descent", "threshold", "ground", "stopped", "bolter")


@njit(cache=True, inline="always")
def update_phase(phase, obs, hook_x_from_ramp, beam_tan, level_height, threshold, landing_length, with_carrier):
    """Next phase from the observation (phases only move forward)."""
    if not with_carrier or phase >= PHASE_THRESHOLD:
        return phase
    if phase == PHASE_LEVEL and obs[OBS_RANGE] * beam_tan < level_height:
        phase = PHASE_DESCENT
    if obs[OBS_HOOK_HEIGHT] <= threshold:
        phase = PHASE_THRESHOLD
    elif hook_x_from_ramp > landing_length:
        phase = PHASE_BOLTER
    return phase
