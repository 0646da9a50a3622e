"""The Zenoh link: state, sensors, loads, timing and events out under tailhook/<vehicle>/..., controls
and pilot input in (payloads: hil/links/payloads.py).

Defaults (hil.toml [zenoh]): peer mode, listening on tcp/127.0.0.1:7447, multicast scouting off,
so nothing leaves the machine unless asked. A Zenoh configuration file, when given, is used as is.
Received samples wait in Zenoh's own ring buffers (no Python callback: Zenoh's threads never take the
interpreter lock from the loop); the loop drains them. In lockstep the loop waits for the controls
that answer the state frame it sent.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .base import INBOX_CAPACITY, ControlInbox
from .payloads import encode_json, encode_loads, encode_sensors, encode_state


def zenoh_config(settings: dict, base_dir: Path | None = None):
    import zenoh

    z = settings["zenoh"]
    if z["config_file"]:
        path = Path(z["config_file"])
        if not path.is_absolute() and base_dir is not None and (base_dir / path).is_file():
            path = base_dir / path
        return zenoh.Config.from_file(str(path))
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(z["mode"]))
    conf.insert_json5("listen/endpoints", json.dumps(z["listen"]))
    conf.insert_json5("connect/endpoints", json.dumps(z["connect"]))
    conf.insert_json5("scouting/multicast/enabled", json.dumps(z["multicast_scouting"]))
    return conf


def _poller(sub):
    """The next buffered sample's payload of subscriber `sub`, or None."""
    def poll():
        sample = sub.try_recv()
        return None if sample is None else sample.payload.to_bytes()
    return poll


class ZenohLink:
    """The simulator's side of the Zenoh link."""
    name = "zenoh"

    def __init__(self, settings: dict, cmd_lo: np.ndarray, cmd_hi: np.ndarray, base_dir: Path | None = None):
        import zenoh

        self._zenoh = zenoh
        self.prefix = f"tailhook/{settings['vehicle']}"
        # Sensors and loads are sampled and published half a link period after the state, so that
        # no frame carries every publication (each put costs 50-300 us of the loop's frame).
        self.sensor_phase = settings["rates"]["link_divisor"] // 2
        self.max_age_ns = int(settings["failsafe"]["controls_max_age_s"] * 1e9)
        self.session = zenoh.open(zenoh_config(settings, base_dir))
        json_enc = zenoh.Encoding.APPLICATION_JSON
        pub = lambda name, **kw: self.session.declare_publisher(f"{self.prefix}/{name}", encoding=json_enc, **kw)  # noqa: E731
        fast = dict(congestion_control=zenoh.CongestionControl.DROP, express=True)
        self.pub_state, self.pub_sensors = pub("state", **fast), pub("sensors", **fast)
        self.pub_loads, self.pub_timing = pub("loads", **fast), pub("timing")
        self.pub_events = pub("events", congestion_control=zenoh.CongestionControl.BLOCK, reliability=zenoh.Reliability.RELIABLE)
        self._subs = [self.session.declare_subscriber(f"{self.prefix}/{name}", zenoh.handlers.RingChannel(INBOX_CAPACITY))
                      for name in ("controls", "pilot")]
        self.controls, self.pilot = (ControlInbox(cmd_lo, cmd_hi, _poller(sub)) for sub in self._subs)

    def send(self, k: int, plant, imu, gps, state_due: bool, link_due: bool) -> None:
        if link_due:
            self.pub_state.put(encode_state(k, plant.phase, plant.truth, plant.obs))
        if imu is not None:
            self.pub_sensors.put(encode_sensors(plant.t_s, imu))
        if state_due:
            self.pub_loads.put(encode_loads(plant.truth))

    def receive(self, k: int, lockstep: bool, timeout_s: float):
        """The newest valid controls (pilot input wins while fresh), or, in lockstep, the controls
        answering frame k (None if none came within timeout_s). Returns (cmd, wall ns) or None."""
        pilot = self.pilot.latest()
        if lockstep:
            got = self.controls.wait_for_frame(k, timeout_s)
        else:
            got = self.controls.latest()
        if pilot is not None and time.monotonic_ns() - pilot[1] <= self.max_age_ns:
            return pilot
        return got

    def timing(self, report: dict) -> None:
        self.pub_timing.put(encode_json(report))

    def event(self, t_s: float, name: str, detail: str = "") -> None:
        self.pub_events.put(encode_json({"t_s": t_s, "event": name, "detail": detail}))

    def counters(self) -> dict:
        return {"controls": self.controls.counters(), "pilot": self.pilot.counters()}

    def close(self) -> None:
        for s in self._subs:
            s.undeclare()
        time.sleep(0.05)  # let the reliable events flush
        try:
            self.session.close()
        except self._zenoh.ZError:  # a peer that died without closing can make the close time out
            pass

