"""The Zenoh payloads (schema `tailhook.hil/1`, JSON, `application/json`): what the simulator
publishes under tailhook/<vehicle>/... and the controls it accepts. The README documents them.

Published: `state` (every link frame: frame counter, time, phase, NED truth, air data and the
flight controller's observation), `sensors` (IMU at the sensor rate), `loads` (ground loads at the
state rate), `timing` (loop timing at the timing rate), `events` (as they happen).
Accepted on `controls` and `pilot`: {"schema", "frame", "elevator_rad", "aileron_rad", "rudder_rad",
"flap_rad", "throttle"}; `frame` is the state frame the controls answer (lockstep waits for it).
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..control.interface import N_CMD
from ..runtime.plant import TRUTH

SCHEMA = "tailhook.hil/1"
CONTROL_FIELDS = ("elevator_rad", "aileron_rad", "rudder_rad", "flap_rad", "throttle")
OBS_NAMES = ("time_s", "airspeed_mps", "alpha_rad", "beta_rad", "roll_rad", "pitch_rad", "yaw_rad", "p_rps", "q_rps",
             "r_rps", "hook_height_m", "aim_height_m", "aim_height_rate_mps", "range_m", "range_rate_mps",
             "lateral_m", "lateral_rate_mps", "climb_rate_mps", "altitude_m")
MAX_CONTROL_BYTES = 4096
RANGE_SLACK = 1e-6  # of the range: a limit computed in another unit, or sent as float32, differs in the last digits


class PayloadError(ValueError):
    """A message that is malformed, of another schema, out of range or not finite."""


def _list(a) -> list:
    return [float(v) for v in a]


def encode_state(frame: int, phase: str, truth: np.ndarray, obs: np.ndarray) -> bytes:
    t = TRUTH
    return json.dumps({
        "schema": SCHEMA, "frame": frame, "t_s": float(truth[t["t_s"]]), "phase": phase,
        "position_ned_m": _list(truth[t["north_m"]:t["north_m"] + 3]),
        "velocity_ned_mps": _list(truth[t["vn_mps"]:t["vn_mps"] + 3]),
        "quaternion_wxyz": _list(truth[t["qw"]:t["qw"] + 4]),
        "rates_frd_rps": _list(truth[t["p_rps"]:t["p_rps"] + 3]),
        "airspeed_mps": float(truth[t["airspeed_mps"]]), "alpha_rad": float(truth[t["alpha_rad"]]),
        "beta_rad": float(truth[t["beta_rad"]]),
        "obs": dict(zip(OBS_NAMES, _list(obs))),
    }, separators=(",", ":")).encode()


def encode_sensors(t_s: float, imu: np.ndarray) -> bytes:
    return json.dumps({"schema": SCHEMA, "t_s": t_s, "accel_frd_mps2": _list(imu[0:3]), "gyro_frd_rps": _list(imu[3:6]),
                       "mag_frd_gauss": _list(imu[6:9]), "abs_pressure_hpa": float(imu[9]),
                       "diff_pressure_hpa": float(imu[10]), "pressure_alt_m": float(imu[11]),
                       "temperature_c": float(imu[12])}, separators=(",", ":")).encode()


def encode_loads(truth: np.ndarray) -> bytes:
    t = TRUTH
    return json.dumps({"schema": SCHEMA, "t_s": float(truth[t["t_s"]]), "hook_load_N": float(truth[t["hook_load_N"]]),
                       "tire_nose_N": float(truth[t["tire_nose_N"]]),
                       "tire_main_left_N": float(truth[t["tire_main_left_N"]]),
                       "tire_main_right_N": float(truth[t["tire_main_right_N"]]), "wire": int(truth[t["wire"]]),
                       "engaged": bool(truth[t["engaged"]])}, separators=(",", ":")).encode()


def encode_json(obj: dict) -> bytes:
    return json.dumps({"schema": SCHEMA, **obj}, separators=(",", ":")).encode()


def decode_controls(payload: bytes, lo: np.ndarray, hi: np.ndarray) -> tuple[int, np.ndarray]:
    """(frame, commands (N_CMD)) of a controls message; PayloadError naming what is wrong. lo, hi:
    the commands' allowed ranges (the airframe's surface and throttle limits)."""
    if len(payload) > MAX_CONTROL_BYTES:
        raise PayloadError(f"controls: {len(payload)} bytes; at most {MAX_CONTROL_BYTES}")
    try:
        msg = json.loads(payload)
    except (ValueError, UnicodeDecodeError) as exc:
        raise PayloadError(f"controls: not JSON ({exc})") from None
    if not isinstance(msg, dict):
        raise PayloadError("controls: expected a JSON object")
    if msg.get("schema") != SCHEMA:
        raise PayloadError(f"controls: schema {msg.get('schema')!r}; expected {SCHEMA!r}")
    frame = msg.get("frame")
    if not isinstance(frame, int) or isinstance(frame, bool) or frame < 0:
        raise PayloadError(f"controls: 'frame' {frame!r}; expected an integer >= 0")
    cmd = np.empty(N_CMD)
    for i, name in enumerate(CONTROL_FIELDS):
        v = msg.get(name)
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise PayloadError(f"controls: {name!r} {v!r}; expected a number")
        if not math.isfinite(v):
            raise PayloadError(f"controls: {name!r} is not finite")
        slack = RANGE_SLACK * (hi[i] - lo[i])
        if not lo[i] - slack <= v <= hi[i] + slack:
            raise PayloadError(f"controls: {name!r} {v!r} out of range; expected [{lo[i]:g}, {hi[i]:g}]")
        cmd[i] = v
    return frame, cmd
