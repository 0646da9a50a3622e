"""The PX4 simulator link (MAVLink 2, common dialect, pymavlink): the simulator is the TCP server
PX4 SITL connects to (hil.toml [px4], 127.0.0.1:4560).

Out: HIL_SENSOR (id 0) at the sensor rate, accelerometer and gyro every sample, magnetometer,
barometer and differential pressure every MAG_BARO_EVERY samples, with the matching
`fields_updated` bits; HIL_GPS at the GPS rate around hil.toml's home point; HIL_STATE_QUATERNION
(ground truth) at the state rate; DEBUG_FLOAT_ARRAY "thk_obs" at the link rate (the
carrier-relative observation, for a controller that flies the approach; array_id 0 while airborne);
a HEARTBEAT each second. In: HIL_ACTUATOR_CONTROLS, mapped to the commands through [px4]'s
mapping; in lockstep the controls must answer the last HIL_SENSOR's time_usec (PX4's clock is the
simulator's). Optional MAVLink 2 signing: with a key, unsigned messages are refused.
"""

from __future__ import annotations

import math
import os
import time
from collections import Counter

import numpy as np

from ..runtime.plant import TRUTH
from .base import poll_until

MAG_BARO_EVERY = 5          # HIL_SENSOR samples per magnetometer / barometer update (50 Hz at 250 Hz)
FIELDS_IMU = 0x3F           # x/y/z acc, x/y/z gyro
FIELDS_MAG_BARO = 0x1FC0    # x/y/z mag, abs pressure, diff pressure, pressure alt, temperature
OBS_ARRAY_NAME = "thk_obs"  # DEBUG_FLOAT_ARRAY name (at most 10 characters)
MAPPED = ("elevator", "aileron", "rudder", "flap", "throttle")


def time_usec(t_s: float) -> int:
    """The simulator's clock as PX4 takes it: simulated µs (from 1 µs, never 0)."""
    return int(round(t_s * 1e6)) + 1


class Px4Link:
    name = "px4"
    sensor_phase = 0  # HIL_SENSOR goes with the link frame: PX4's lockstep answers it

    def __init__(self, settings: dict, cmd_lo: np.ndarray, cmd_hi: np.ndarray):
        os.environ["MAVLINK20"] = "1"
        from pymavlink import mavutil

        mavutil.set_dialect("common")
        self.mavlink = mavutil.mavlink
        px = settings["px4"]
        self.conn = mavutil.mavlink_connection(f"tcpin:{px['host']}:{px['port']}", source_system=px["system_id"],
                                               source_component=px["component_id"])
        self.lo, self.hi = np.asarray(cmd_lo, float), np.asarray(cmd_hi, float)
        self.maps = np.array([px[name] for name in MAPPED])
        self.signing = bool(px["signing_key_hex"])
        if self.signing:
            self.conn.setup_signing(bytes.fromhex(px["signing_key_hex"]), sign_outgoing=True,
                                    allow_unsigned_callback=lambda *_: False)
        self.samples = 0
        self.last_gps = np.zeros(8)
        self.last_sensor_usec = -1
        self.last: tuple[np.ndarray, int] | None = None
        self.last_usec = -1
        self.accepted = 0
        self.rejected: Counter = Counter()
        self.first_error: str | None = None
        self.heartbeat_ns = 0
        self.peer_heartbeats = 0

    # -- out
    def send(self, k: int, plant, imu, gps, state_due: bool, link_due: bool) -> None:
        mav, t = self.conn.mav, plant.t_s
        usec = time_usec(t)
        now = time.monotonic_ns()
        if now - self.heartbeat_ns > 1_000_000_000:
            self.heartbeat_ns = now
            mav.heartbeat_send(self.mavlink.MAV_TYPE_GENERIC, self.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        if link_due:
            obs = [float(v) for v in plant.obs] + [0.0] * (58 - len(plant.obs))
            mav.debug_float_array_send(usec, OBS_ARRAY_NAME.encode(), 0 if plant.phase == "airborne" else 1, obs)
        if imu is not None:
            fields = FIELDS_IMU | (FIELDS_MAG_BARO if self.samples % MAG_BARO_EVERY == 0 else 0)
            self.samples += 1
            mav.hil_sensor_send(usec, *(float(v) for v in imu[:13]), fields, id=0)
            self.last_sensor_usec = usec
        if gps is not None:
            self.last_gps[:] = gps
            vn, ve, vd = gps[3], gps[4], gps[5]
            ground = math.hypot(vn, ve)
            cog = int(round(math.degrees(math.atan2(ve, vn)) % 360.0 * 100.0)) if ground > 0.5 else 65535
            mav.hil_gps_send(usec, 3, int(round(gps[0] * 1e7)), int(round(gps[1] * 1e7)), int(round(gps[2] * 1e3)),
                             int(round(gps[6] * 100)), int(round(gps[7] * 100)), int(round(ground * 100)),
                             int(round(vn * 100)), int(round(ve * 100)), int(round(vd * 100)), cog, 12, id=0, yaw=0)
        if state_due:
            tr = plant.truth
            q = [float(v) for v in tr[TRUTH["qw"]:TRUTH["qw"] + 4]]
            lat, lon = int(round(self.last_gps[0] * 1e7)), int(round(self.last_gps[1] * 1e7))
            mav.hil_state_quaternion_send(usec, q, *(float(v) for v in tr[TRUTH["p_rps"]:TRUTH["p_rps"] + 3]), lat, lon,
                                          int(round(-tr[TRUTH["down_m"]] * 1e3)),
                                          *(int(round(v * 100)) for v in tr[TRUTH["vn_mps"]:TRUTH["vn_mps"] + 3]),
                                          int(round(tr[TRUTH["airspeed_mps"]] * 100)),
                                          int(round(tr[TRUTH["airspeed_mps"]] * 100)),
                                          *(int(round(v / 9.80665 * 1000)) for v in tr[TRUTH["fx_mps2"]:TRUTH["fx_mps2"] + 3]))

    # -- in
    def _reject(self, reason: str, detail: str = "") -> None:
        self.rejected[reason] += 1
        if self.first_error is None:
            self.first_error = f"{reason}{': ' + detail if detail else ''}"

    def _take(self, msg) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self._reject("bad data (not a MAVLink frame, bad CRC or truncated)")
            return
        if kind == "HEARTBEAT":
            self.peer_heartbeats += 1
            return
        if kind != "HIL_ACTUATOR_CONTROLS":
            return
        if self.signing and not getattr(msg, "_signed", False):
            self._reject("unsigned")
            return
        controls = np.asarray(msg.controls, float)
        if controls.shape != (16,) or not np.all(np.isfinite(controls)):
            self._reject("non-finite controls")
            return
        used = self.maps[:, 0].astype(np.int64)
        if np.any(np.abs(controls[used]) > 1.0 + 1e-6):
            self._reject("out of range", f"controls {np.round(controls[used], 4).tolist()} outside [-1, 1]")
            return
        # Normalised controls in range; the surfaces and the engine saturate at their limits.
        cmd = np.clip(self.maps[:, 2] + self.maps[:, 1] * controls[used], self.lo, self.hi)
        self.accepted += 1
        self.last, self.last_usec = (cmd, time.monotonic_ns()), int(msg.time_usec)

    def _drain(self) -> None:
        msg = self.conn.recv_match(blocking=False)
        while msg is not None:
            self._take(msg)
            msg = self.conn.recv_match(blocking=False)

    def _answer(self):
        """The controls answering the last HIL_SENSOR, once they have come (else None)."""
        self._drain()
        return self.last if self.last_usec == self.last_sensor_usec else None

    def receive(self, k: int, lockstep: bool, timeout_s: float):
        if not lockstep:
            self._drain()
            return self.last
        return poll_until(self._answer, timeout_s)

    def timing(self, report: dict) -> None:
        pass

    def event(self, t_s: float, name: str, detail: str = "") -> None:
        self.conn.mav.statustext_send(self.mavlink.MAV_SEVERITY_INFO, f"{name} {detail}".strip()[:50].encode())

    def counters(self) -> dict:
        return {"controls": {"accepted": self.accepted, "rejected": dict(self.rejected), "first_error": self.first_error},
                "heartbeats_received": self.peer_heartbeats}

    def close(self) -> None:
        self.conn.close()
