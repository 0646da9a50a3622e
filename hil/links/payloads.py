"""The Zenoh payloads (schema `tailhook.hil/1`, JSON, `application/json`): what the simulator
publishes under tailhook/<vehicle>/... and the controls it accepts. The README documents them.

Published: `state` (every link frame: frame counter, time, phase, NED truth, air data and the
flight controller's observation), `sensors` (IMU at the sensor rate), `loads` (ground loads at the
state rate), `timing` (loop timing at the timing rate), `events` (as they happen).
Accepted on `controls` and `pilot`: {"schema", "frame", "elevator_rad", "aileron_rad", "rudder_rad",
"flap_rad", "throttle"}; `frame` is the state frame the controls answer (lockstep waits for it).
"""

from __future__ import annotations

import math

import numpy as np
import orjson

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


_T = TRUTH
# orjson: compact JSON, shortest round-trip floats (as json's), a non-finite number as null; about
# 6x faster than json on the loop's payloads (26 -> 4 us for the state), and it parses only strict
# JSON (no NaN or Infinity literals).
_DUMPS = orjson.dumps


def encode_state(frame: int, phase: str, truth: np.ndarray, obs: np.ndarray) -> bytes:
    t = truth.tolist()  # C-level conversion: the loop pays for this every link frame
    return _DUMPS({
        "schema": SCHEMA, "frame": frame, "t_s": t[_T["t_s"]], "phase": phase,
        "position_ned_m": t[_T["north_m"]:_T["north_m"] + 3], "velocity_ned_mps": t[_T["vn_mps"]:_T["vn_mps"] + 3],
        "quaternion_wxyz": t[_T["qw"]:_T["qw"] + 4], "rates_frd_rps": t[_T["p_rps"]:_T["p_rps"] + 3],
        "airspeed_mps": t[_T["airspeed_mps"]], "alpha_rad": t[_T["alpha_rad"]], "beta_rad": t[_T["beta_rad"]],
        "obs": dict(zip(OBS_NAMES, obs.tolist())),
    })


def encode_sensors(t_s: float, imu: np.ndarray) -> bytes:
    v = imu.tolist()
    return _DUMPS({"schema": SCHEMA, "t_s": t_s, "accel_frd_mps2": v[0:3], "gyro_frd_rps": v[3:6],
                   "mag_frd_gauss": v[6:9], "abs_pressure_hpa": v[9], "diff_pressure_hpa": v[10],
                   "pressure_alt_m": v[11], "temperature_c": v[12]})


def encode_loads(truth: np.ndarray) -> bytes:
    t = truth.tolist()
    return _DUMPS({"schema": SCHEMA, "t_s": t[_T["t_s"]], "hook_load_N": t[_T["hook_load_N"]],
                   "tire_nose_N": t[_T["tire_nose_N"]], "tire_main_left_N": t[_T["tire_main_left_N"]],
                   "tire_main_right_N": t[_T["tire_main_right_N"]], "wire": int(t[_T["wire"]]),
                   "engaged": bool(t[_T["engaged"]])})


def encode_json(obj: dict) -> bytes:
    return _DUMPS({"schema": SCHEMA, **obj})


def decode_controls(payload: bytes, lo: np.ndarray, hi: np.ndarray) -> tuple[int, np.ndarray]:
    """(frame, commands (N_CMD)) of a controls message; PayloadError naming what is wrong. lo, hi:
    the commands' allowed ranges (the airframe's surface and throttle limits)."""
    if len(payload) > MAX_CONTROL_BYTES:
        raise PayloadError(f"controls: {len(payload)} bytes; at most {MAX_CONTROL_BYTES}")
    try:
        msg = orjson.loads(payload)
    except orjson.JSONDecodeError as exc:
        hint = "; NaN and Infinity are not JSON: the controls must be finite" if (
            b"NaN" in payload or b"Infinity" in payload) else ""
        raise PayloadError(f"controls: not JSON ({exc}){hint}") from None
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
