"""ArduPilot's JSON SITL link (`--model JSON:127.0.0.1`): UDP, the simulator bound to 127.0.0.1:9002
(hil.toml [ardupilot]).

In: servo packets, little-endian, `<HHI16H` (magic 18458, 40 bytes) or `<HHI32H` (magic 29569,
72 bytes, SERVO_32_ENABLE): magic, requested frame rate, frame counter, PWM [µs]. A counter lower
than the last means SITL restarted (counted; the counter starts again), unless it comes from the same
client within RESTART_GAP_S of the last packet taken: then it is a datagram overtaken on the way
(UDP reorders), and its controls, older than those taken, are ignored (counted late); the same counter
again is a duplicate: its controls are ignored, but it means the client did not get the answer (a
datagram lost), so the state is sent again at the next link frame (in lockstep, when the loop sends
the frame it waits on again). PWM is mapped to the commands through [ardupilot]'s mapping; a
mapped channel outside its PWM range (widened by PWM_SLACK) rejects the packet.
Out: one JSON object per datagram, framed by newlines, to the address of the last servo packet:
timestamp [s], imu.gyro [rad/s], imu.accel_body [m/s^2, specific force], position [m NED],
velocity [m/s NED], quaternion [w, x, y, z], airspeed [m/s], and `tailhook` {phase, obs} (ignored by
ArduPilot; the observation a client needs to fly the approach). In lockstep the loop waits for a new
servo packet at each link frame and answers it.
"""

from __future__ import annotations

import socket
import struct
import time
from collections import Counter

import numpy as np
import orjson

from ..runtime.plant import TRUTH
from .base import poll_until

MAGIC_16, MAGIC_32 = 18458, 29569
FORMATS = {MAGIC_16: struct.Struct("<HHI16H"), MAGIC_32: struct.Struct("<HHI32H")}
PWM_SLACK = 200.0  # µs beyond a mapped channel's range still read (and the command clipped)
MAPPED = ("elevator", "aileron", "rudder", "flap", "throttle")
RESTART_GAP_S = 0.5  # a lower counter sooner than this after the last packet taken, from the same client: late


class PacketError(ValueError):
    pass


def decode_servo(data: bytes) -> tuple[int, int, np.ndarray]:
    """(frame rate, frame counter, PWM (16 or 32,)) of a servo packet; PacketError otherwise."""
    if len(data) < 2:
        raise PacketError(f"servo packet of {len(data)} bytes")
    magic = struct.unpack_from("<H", data)[0]
    fmt = FORMATS.get(magic)
    if fmt is None:
        raise PacketError(f"magic {magic}; expected {MAGIC_16} (16 channels) or {MAGIC_32} (32 channels)")
    if len(data) != fmt.size:
        raise PacketError(f"{len(data)} bytes for magic {magic}; expected {fmt.size}")
    fields = fmt.unpack(data)
    return fields[1], fields[2], np.array(fields[3:], float)


class ArduPilotLink:
    name = "ardupilot"
    sensor_phase = 0  # the JSON answer carries the IMU: sampled on the link frame

    def __init__(self, settings: dict, cmd_lo: np.ndarray, cmd_hi: np.ndarray):
        ap = settings["ardupilot"]
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((ap["host"], ap["port"]))
        self.sock.setblocking(False)
        self.maps = np.array([ap[name] for name in MAPPED])
        self.lo, self.hi = np.asarray(cmd_lo, float), np.asarray(cmd_hi, float)
        self.peer = None
        self.frame_count = -1
        self.fresh = False          # a new servo packet since the last answer
        self.again = False          # a duplicate since the last answer: the client lost it, answer again
        self.last: tuple[np.ndarray, int] | None = None
        self.accepted = 0
        self.rejected: Counter = Counter()
        self.first_error: str | None = None
        self.resets = 0
        self.duplicates = 0
        self.late = 0
        self.taken_ns = 0            # when the last packet was taken

    def _reject(self, reason: str, detail: str) -> None:
        self.rejected[reason] += 1
        if self.first_error is None:
            self.first_error = f"{reason}: {detail}"

    def _take(self, data: bytes, addr) -> None:
        try:
            _, count, pwm = decode_servo(data)
        except PacketError as exc:
            self._reject("malformed", str(exc))
            return
        ch = self.maps[:, 0].astype(np.int64) - 1
        if np.any(ch >= pwm.size):
            self._reject("too few channels", f"{pwm.size} channels, the mapping reads channel {int(ch.max()) + 1}")
            return
        p = pwm[ch]
        lo_pwm, hi_pwm = self.maps[:, 1], self.maps[:, 2]
        if np.any(p < lo_pwm - PWM_SLACK) or np.any(p > hi_pwm + PWM_SLACK):
            self._reject("out of range", f"PWM {p.tolist()} on channels {(ch + 1).tolist()}")
            return
        now = time.monotonic_ns()
        if count < self.frame_count:
            if addr == self.peer and now - self.taken_ns < RESTART_GAP_S * 1e9:
                self.late += 1
                return
            self.resets += 1
        elif count == self.frame_count:
            self.duplicates += 1
            self.peer, self.again = addr, True
            return
        self.frame_count, self.peer = count, addr
        frac = (p - lo_pwm) / (hi_pwm - lo_pwm)
        cmd = np.clip(self.maps[:, 3] + frac * (self.maps[:, 4] - self.maps[:, 3]), self.lo, self.hi)
        self.accepted += 1
        self.last, self.fresh, self.taken_ns = (cmd, now), True, now

    def _drain(self) -> None:
        while True:
            try:
                data, addr = self.sock.recvfrom(2048)
            except BlockingIOError:
                return
            self._take(data, addr)

    def _answer(self):
        """The newest controls once a new servo packet has come (else None)."""
        self._drain()
        return self.last if self.fresh else None

    def receive(self, k: int, lockstep: bool, timeout_s: float):
        if not lockstep:
            self._drain()
            return self.last
        return poll_until(self._answer, timeout_s)

    def send(self, k: int, plant, imu, gps, state_due: bool, link_due: bool) -> None:
        if not link_due or self.peer is None or not (self.fresh or self.again):
            return
        tr, t = plant.truth, TRUTH
        accel = imu[0:3] if imu is not None else tr[t["fx_mps2"]:t["fx_mps2"] + 3]
        gyro = imu[3:6] if imu is not None else tr[t["p_rps"]:t["p_rps"] + 3]
        obj = {"timestamp": float(tr[t["t_s"]]),
               "imu": {"gyro": [float(v) for v in gyro], "accel_body": [float(v) for v in accel]},
               "position": [float(v) for v in tr[t["north_m"]:t["north_m"] + 3]],
               "velocity": [float(v) for v in tr[t["vn_mps"]:t["vn_mps"] + 3]],
               "quaternion": [float(v) for v in tr[t["qw"]:t["qw"] + 4]],
               "airspeed": float(tr[t["airspeed_mps"]]),
               # Not read by ArduPilot (its parser takes the fields it knows): the carrier-relative
               # observation, for a client that flies the approach, and the run's phase.
               "tailhook": {"phase": plant.phase, "obs": plant.obs.tolist()}}
        self.sock.sendto(b"\n" + orjson.dumps(obj) + b"\n", self.peer)
        self.fresh = self.again = False

    def timing(self, report: dict) -> None:
        pass

    def event(self, t_s: float, name: str, detail: str = "") -> None:
        pass

    def counters(self) -> dict:
        return {"controls": {"accepted": self.accepted, "late": self.late, "rejected": dict(self.rejected),
                             "first_error": self.first_error},
                "resets": self.resets, "duplicates": self.duplicates}

    def close(self) -> None:
        self.sock.close()
