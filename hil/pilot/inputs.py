"""Where the pilot's stick comes from: a gamepad or joystick and the keyboard through SDL's event
queue (pygame), or MAVLink MANUAL_CONTROL from a ground station. Each source's `poll()` takes what
has arrived (never waits) into `stick` (hil.pilot.modes STICK_* layout) and `waveoff`.

Mappings come from hil.toml [pilot]:
- keyboard (the small "tailhook pilot" window must have the focus): arrows pitch (Down: back, nose up)
  and roll, Z and X rudder, held keys at `keyboard_deflection`; W and S step the throttle lever;
  space waves off.
- gamepad: `gamepad_axes` (SDL axis indices of pitch, roll, yaw; SDL gives -1 for a stick pushed
  forward, which is the nose-down sense here); `gamepad_throttle_axis` (-1: none, the lever steps on
  buttons 4 and 5); `gamepad_waveoff_button`. Inside `deadband` an axis reads 0.
- MAVLink MANUAL_CONTROL (listening on `mavlink_host`:`mavlink_port`, UDP): x pitch (+ forward: nose
  down), y roll, r yaw in [-1000, 1000], z throttle in [0, 1000], buttons bit
  `mavlink_waveoff_button` waves off. Out-of-range or non-finite fields are refused and counted.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..config import ConfigError
from .modes import N_STICK, STICK_PITCH, STICK_ROLL, STICK_THROTTLE, STICK_YAW

INPUTS = ("keyboard", "gamepad", "mavlink")


class _Stick:
    def __init__(self):
        self.stick = np.zeros(N_STICK)
        self.waveoff = False
        self.counters = {"accepted": 0, "rejected": 0}

    def close(self) -> None:
        pass


class PygameInput(_Stick):
    """The keyboard or a gamepad, read from SDL's event queue (so scripted events drive it too)."""

    def __init__(self, kind: str, settings: dict, say=print):
        super().__init__()
        headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
        if kind == "gamepad" and headless:
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # a gamepad needs SDL's events, not a window
        import pygame

        self.pg, self.kind, self.s = pygame, kind, settings
        try:
            pygame.display.init()
            pygame.joystick.init()
            if kind == "keyboard":
                pygame.display.set_mode((420, 60))
        except pygame.error as exc:
            raise ConfigError(f"--pilot-input {kind}: SDL cannot start ({exc}); the keyboard needs a window "
                              "on a display; use --pilot-input gamepad or mavlink without one") from None
        self.keys: set[int] = set()
        self.sticks = {}
        self.stick[STICK_THROTTLE] = 0.0
        if kind == "keyboard":
            pygame.display.set_caption("tailhook pilot: arrows pitch/roll, Z X rudder, W S throttle, space wave-off")
        else:
            for i in range(pygame.joystick.get_count()):
                j = pygame.joystick.Joystick(i)
                self.sticks[j.get_instance_id()] = j
            if not self.sticks and os.environ.get("SDL_VIDEODRIVER") != "dummy":
                say("pilot: no gamepad connected yet (one plugged in later is taken)")

    def _axis(self, value: float) -> float:
        dead = self.s["deadband"]
        if abs(value) <= dead:
            return 0.0
        return math.copysign((abs(value) - dead) / (1.0 - dead), value)

    def poll(self) -> None:
        pg = self.pg
        for e in pg.event.get():
            if e.type == pg.KEYDOWN:
                self.keys.add(e.key)
                if e.key == pg.K_SPACE:
                    self.waveoff = True
                elif e.key in (pg.K_w, pg.K_s):
                    step = self.s["throttle_step"] * (1.0 if e.key == pg.K_w else -1.0)
                    self.stick[STICK_THROTTLE] = min(1.0, max(0.0, self.stick[STICK_THROTTLE] + step))
                self.counters["accepted"] += 1
            elif e.type == pg.KEYUP:
                self.keys.discard(e.key)
            elif e.type == pg.JOYAXISMOTION:
                pitch, roll, yaw = self.s["gamepad_axes"]
                v = self._axis(float(e.value))
                if e.axis == pitch:
                    self.stick[STICK_PITCH] = v
                elif e.axis == roll:
                    self.stick[STICK_ROLL] = v
                elif e.axis == yaw:
                    self.stick[STICK_YAW] = v
                elif e.axis == self.s["gamepad_throttle_axis"]:
                    self.stick[STICK_THROTTLE] = 0.5 * (1.0 - float(e.value))  # lever forward (-1): full
                self.counters["accepted"] += 1
            elif e.type == pg.JOYBUTTONDOWN:
                if e.button == self.s["gamepad_waveoff_button"]:
                    self.waveoff = True
                elif e.button in (4, 5) and self.s["gamepad_throttle_axis"] < 0:
                    step = self.s["throttle_step"] * (1.0 if e.button == 5 else -1.0)
                    self.stick[STICK_THROTTLE] = min(1.0, max(0.0, self.stick[STICK_THROTTLE] + step))
                self.counters["accepted"] += 1
            elif e.type == pg.JOYDEVICEADDED:
                j = pg.joystick.Joystick(e.device_index)
                self.sticks[j.get_instance_id()] = j
        if self.kind == "keyboard":
            k, d = self.keys, self.s["keyboard_deflection"]
            self.stick[STICK_PITCH] = d * ((pg.K_DOWN in k) - (pg.K_UP in k))
            self.stick[STICK_ROLL] = d * ((pg.K_RIGHT in k) - (pg.K_LEFT in k))
            self.stick[STICK_YAW] = d * ((pg.K_x in k) - (pg.K_z in k))

    def close(self) -> None:
        self.pg.display.quit()


class ManualControlInput(_Stick):
    """MAVLink MANUAL_CONTROL from a ground station, on UDP."""

    def __init__(self, settings: dict, say=print):
        super().__init__()
        from pymavlink import mavutil

        self.s = settings
        self.conn = mavutil.mavlink_connection(f"udpin:{settings['mavlink_host']}:{settings['mavlink_port']}",
                                               source_system=1, source_component=200)

    def poll(self) -> None:
        while True:
            try:
                msg = self.conn.recv_msg()
            except Exception:  # a malformed datagram: pymavlink raises on some of what it cannot parse
                self.counters["rejected"] += 1
                continue
            if msg is None:
                return
            self._take(msg)

    def _take(self, msg) -> None:
        """One parsed message: MANUAL_CONTROL in range moves the stick, anything malformed is counted."""
        kind = msg.get_type()
        if kind == "BAD_DATA":  # bytes that are no MAVLink message (or fail their checksum)
            self.counters["rejected"] += 1
            return
        if kind != "MANUAL_CONTROL":
            return
        x, y, z, r = (float(v) for v in (msg.x, msg.y, msg.z, msg.r))
        if not (abs(x) <= 1000 and abs(y) <= 1000 and abs(r) <= 1000 and 0 <= z <= 1000):
            self.counters["rejected"] += 1
            return
        self.stick[STICK_PITCH], self.stick[STICK_ROLL] = -x / 1000.0, y / 1000.0
        self.stick[STICK_YAW], self.stick[STICK_THROTTLE] = r / 1000.0, z / 1000.0
        if int(msg.buttons) >> self.s["mavlink_waveoff_button"] & 1:
            self.waveoff = True
        self.counters["accepted"] += 1

    def close(self) -> None:
        self.conn.close()


def open_input(kind: str, settings: dict, say=print):
    if kind in ("keyboard", "gamepad"):
        return PygameInput(kind, settings, say)
    if kind == "mavlink":
        return ManualControlInput(settings, say)
    raise ConfigError(f"--pilot-input {kind!r}: expected one of {', '.join(INPUTS)}")
