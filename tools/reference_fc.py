"""The external reference flight controller: the paper's control law (hil/control/reference_law.py,
the same component as the built-in one) as a separate process that flies the default approach to
the trap over a link.

    python tools/reference_fc.py --link zenoh [--connect tcp/127.0.0.1:7447] [--vehicle f1]
    python tools/reference_fc.py --link px4 [--host 127.0.0.1 --port 4560]
    python tools/reference_fc.py --link ardupilot [--host 127.0.0.1 --port 9002]

Zenoh: subscribes to tailhook/<vehicle>/state, answers each state frame on .../controls with the
law's commands (so lockstep advances at the link rate). PX4: the flight controller's side of the
simulator protocol: connects to the simulator's TCP port, answers each HIL_SENSOR with
HIL_ACTUATOR_CONTROLS (controls mapped back through hil.toml's [px4] mapping); the carrier-relative
observation comes in DEBUG_FLOAT_ARRAY (name "thk_obs"), what a ship-relative navigation
system would give it. ArduPilot: an ArduPilot-style client of the JSON link: sends 16-channel servo
packets (the commands mapped to PWM through hil.toml's [ardupilot] mapping), one per JSON state
received, reading the observation from the state's `tailhook` field.
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hil.config import load_config, load_hil_settings  # noqa: E402
from hil.control.interface import N_CMD, N_OBS  # noqa: E402
from hil.control.reference_law import law_step  # noqa: E402
from hil.links.payloads import CONTROL_FIELDS, OBS_NAMES, SCHEMA  # noqa: E402
from hil.links.px4_link import OBS_ARRAY_NAME  # noqa: E402
from hil.scenario.build import build_approach  # noqa: E402


class Law:
    """The reference law at the link's period, from the scenario's trim."""

    def __init__(self, cfg, period_s: float):
        sim = build_approach(cfg)
        self.law, self.state = sim.law, sim.law_state
        self.cmd = sim.state.cmd.copy()
        self.period_s = period_s

    def update(self, obs: np.ndarray) -> np.ndarray:
        law_step(self.law, self.state, obs, self.period_s, self.cmd)
        return self.cmd


def run_zenoh(args, cfg, settings) -> int:
    import zenoh

    period = settings["rates"]["link_divisor"] * cfg.scenario["approach"]["dt_s"]
    law = Law(cfg, period)
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("connect/endpoints", json.dumps([args.connect]))
    conf.insert_json5("scouting/multicast/enabled", json.dumps(False))
    prefix = f"tailhook/{args.vehicle}"
    obs = np.zeros(N_OBS)
    answered, last_t = 0, -1.0
    with zenoh.open(conf) as session:
        pub = session.declare_publisher(f"{prefix}/controls", encoding=zenoh.Encoding.APPLICATION_JSON,
                                        congestion_control=zenoh.CongestionControl.BLOCK, express=True)
        states: queue.Queue = queue.Queue(maxsize=64)
        ended = threading.Event()

        def on_event(sample):
            if json.loads(sample.payload.to_bytes()).get("event") in args.exit_on:
                ended.set()

        # Callbacks only enqueue (Zenoh's threads must not block); the main thread waits on the queue.
        def on_state(sample):
            try:
                states.put_nowait(sample.payload.to_bytes())
            except queue.Full:  # the newest frame matters; the loop sends a waited-for frame again
                pass

        subs = [session.declare_subscriber(f"{prefix}/state", on_state),
                session.declare_subscriber(f"{prefix}/events", on_event)]
        deadline = time.monotonic() + args.max_s
        while time.monotonic() < deadline and not ended.is_set():
            try:
                msg = json.loads(states.get(timeout=0.2))
            except queue.Empty:
                continue
            if msg["t_s"] < last_t:  # the simulator started the scenario again
                law = Law(cfg, period)
            last_t = msg["t_s"]
            if msg.get("phase") != "airborne":
                cmd = law.cmd
            else:
                o = msg["obs"]
                for i, name in enumerate(OBS_NAMES):
                    obs[i] = o[name]
                cmd = law.update(obs)
            out = {"schema": SCHEMA, "frame": msg["frame"]}
            out.update({name: float(cmd[i]) for i, name in enumerate(CONTROL_FIELDS)})
            pub.put(json.dumps(out).encode())
            answered += 1
        for sub in subs:
            sub.undeclare()
    print(json.dumps({"link": "zenoh", "answered": answered}))
    return 0


def run_px4(args, cfg, settings) -> int:
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil

    mavutil.set_dialect("common")
    px = settings["px4"]
    period = settings["rates"]["sensor_divisor"] * cfg.scenario["approach"]["dt_s"]
    law = Law(cfg, period)
    conn = None
    deadline = time.monotonic() + args.max_s
    while conn is None and time.monotonic() < deadline:
        try:
            conn = mavutil.mavlink_connection(f"tcp:{args.host}:{args.port}", source_system=1, source_component=1,
                                              autoreconnect=False, retries=0)
        except OSError:
            time.sleep(0.2)
    if conn is None:
        print("reference_fc: no simulator on the PX4 port", file=sys.stderr)
        return 1
    conn.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_FIXED_WING, mavutil.mavlink.MAV_AUTOPILOT_PX4,
                            mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 0, mavutil.mavlink.MAV_STATE_ACTIVE)
    obs = np.zeros(N_OBS)
    have_obs, airborne, answered = False, True, 0
    maps = [px[name] for name in ("elevator", "aileron", "rudder", "flap", "throttle")]
    while time.monotonic() < deadline:
        msg = conn.recv_match(blocking=True, timeout=1.0)
        if msg is None:
            continue
        kind = msg.get_type()
        if kind == "DEBUG_FLOAT_ARRAY" and msg.name == OBS_ARRAY_NAME:
            obs[:] = msg.data[:N_OBS]
            airborne = msg.array_id == 0
            have_obs = True
        elif kind == "STATUSTEXT" and any(msg.text.startswith(e) for e in args.exit_on):
            break
        elif kind == "HIL_SENSOR":
            cmd = law.update(obs) if (have_obs and airborne) else law.cmd
            controls = [0.0] * 16
            for (idx, scale, offset), value in zip(maps, cmd[:N_CMD]):
                controls[int(idx)] = (value - offset) / scale
            conn.mav.hil_actuator_controls_send(msg.time_usec, controls, 1 | 128, 1)
            answered += 1
    conn.close()
    print(json.dumps({"link": "px4", "answered": answered}))
    return 0


def run_ardupilot(args, cfg, settings) -> int:
    import socket
    import struct

    ap = settings["ardupilot"]
    period = settings["rates"]["link_divisor"] * cfg.scenario["approach"]["dt_s"]
    law = Law(cfg, period)
    maps = [ap[name] for name in ("elevator", "aileron", "rudder", "flap", "throttle")]
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(0.2)
    target = (args.host, args.port)
    pwm, count, answered, last_t = [1500] * 16, 0, 0, -1.0
    cmd = law.cmd
    deadline = time.monotonic() + args.max_s
    silent_since = None
    while time.monotonic() < deadline:
        for (ch, p_lo, p_hi, c_lo, c_hi), value in zip(maps, cmd[:N_CMD]):
            pwm[int(ch) - 1] = int(round(p_lo + (value - c_lo) / (c_hi - c_lo) * (p_hi - p_lo)))
        count += 1
        sock.sendto(struct.pack("<HHI16H", 18458, int(round(1.0 / period)), count, *pwm), target)
        try:
            msg = json.loads(sock.recv(65536))
        except (socket.timeout, ConnectionRefusedError):
            count -= 1  # not answered: the same frame again
            silent_since = silent_since or time.monotonic()
            if answered and time.monotonic() - silent_since > 2.0:
                break  # the simulator has ended
            continue
        silent_since = None
        answered += 1
        if msg["timestamp"] < last_t:
            law = Law(cfg, period)
        last_t = msg["timestamp"]
        th = msg["tailhook"]
        cmd = law.update(np.asarray(th["obs"], float)) if th["phase"] == "airborne" else law.cmd
    print(json.dumps({"link": "ardupilot", "answered": answered}))
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--link", choices=("zenoh", "px4", "ardupilot"), required=True)
    p.add_argument("--connect", default="tcp/127.0.0.1:7447", help="zenoh: the simulator's endpoint")
    p.add_argument("--vehicle", default=None, help="zenoh: the vehicle key (default: hil.toml's)")
    p.add_argument("--host", default="127.0.0.1", help="px4, ardupilot: the simulator's address")
    p.add_argument("--port", type=int, default=None, help="px4, ardupilot: the simulator's TCP / UDP port "
                   "(default: hil.toml's)")
    p.add_argument("--hil-file", default=None, help="HIL settings file (default: the shipped hil.toml)")
    p.add_argument("--max-s", type=float, default=600.0, help="give up after this many wall seconds")
    p.add_argument("--exit-on", nargs="*", default=["run ended"],
                   help="events that end the controller")
    args = p.parse_args(argv)
    cfg, settings = load_config(), load_hil_settings(args.hil_file)
    args.vehicle = args.vehicle or settings["vehicle"]
    args.port = args.port or settings["ardupilot" if args.link == "ardupilot" else "px4"]["port"]
    run = {"zenoh": run_zenoh, "px4": run_px4, "ardupilot": run_ardupilot}[args.link]
    return run(args, cfg, settings)


if __name__ == "__main__":
    sys.exit(main())
