"""What a flight controller sees and commands.

Observation vector (float64, N_OBS), SI units, angles in rad:
  time, airspeed, alpha, beta, roll, pitch, yaw, p, q, r (body rates),
  hook height above the deck (above the ramp point, vertically, while aft of the ramp), hook height above the glide-path aim point (level frame) and its rate,
  range from the hook to the aim point along the landing axis (level frame, positive before it) and
  its rate, lateral offset of the hook from the landing axis (positive to starboard) and its rate,
  climb rate (earth, up positive), altitude of the centre of gravity (up positive).
Command vector (float64, N_CMD): equivalent elevator, aileron, equivalent rudder, DLC flap [rad],
throttle [0..1.2].

A controller is anything with `reset(obs)` and `update(obs, dt, cmd_out)`; the built-in reference
law implements it, and an external flight controller (over Zenoh or MAVLink) replaces it.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

(OBS_TIME, OBS_AIRSPEED, OBS_ALPHA, OBS_BETA, OBS_ROLL, OBS_PITCH, OBS_YAW, OBS_P, OBS_Q, OBS_R,
 OBS_HOOK_HEIGHT, OBS_AIM_HEIGHT, OBS_AIM_HEIGHT_RATE, OBS_RANGE, OBS_RANGE_RATE, OBS_LATERAL,
 OBS_LATERAL_RATE, OBS_CLIMB_RATE, OBS_ALTITUDE) = range(19)
N_OBS = 19
CMD_ELEVATOR, CMD_AILERON, CMD_RUDDER, CMD_FLAP, CMD_THROTTLE = range(5)
N_CMD = 5


class FlightController(Protocol):
    def reset(self, obs: np.ndarray) -> None:
        """Start from the state in obs (integrators, trim)."""

    def update(self, obs: np.ndarray, dt: float, cmd_out: np.ndarray) -> None:
        """Write the commands for the next dt into cmd_out."""
