"""The HIL runtime end to end, with real processes on loopback: the external reference controller
flies the default scenario to a trap over Zenoh, over the PX4 simulator link and, as an
ArduPilot-style client, over the JSON link, in lockstep; and the failsafes: stale controls, a controller killed
mid-approach, garbage, truncated and non-finite messages on each link, SIGTERM, a non-finite state.

Tolerance against the built-in controller's run (the law at 1 ms; the external one at the link's
4 ms): engagement time within 20 ms, stopping distance within 1 %, peak hook load within 2 %."""

import json
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hil.config import DATA_DIR, load_config, load_hil_settings
from hil.links.ardupilot_link import MAGIC_16, MAGIC_32, PacketError, decode_servo
from hil.links.payloads import SCHEMA, PayloadError, decode_controls
from hil.roms import load_rom
from hil.runtime.loop import HilOptions, run_hil
from hil.runtime.plant import HilPlant
from hil.runtime.session import command_limits
from hil.scenario.runs import run_arrest

ROOT = Path(__file__).resolve().parents[1]
TAILHOOK = [sys.executable, "-m", "hil.cli"]
FC = [sys.executable, str(ROOT / "tools" / "reference_fc.py")]


def _settings_file(tmp_path, zenoh_port=17447, px4_port=14560, ap_port=19002, extra=()):
    text = (DATA_DIR / "hil.toml").read_text()
    text = text.replace("tcp/127.0.0.1:7447", f"tcp/127.0.0.1:{zenoh_port}").replace("port = 4560", f"port = {px4_port}")
    text = text.replace("port = 9002", f"port = {ap_port}")
    for old, new in extra:
        assert old in text
        text = text.replace(old, new)
    # A cold numba cache makes a process's start take minutes (CI's first run): wait for the controller.
    text = text.replace("startup_timeout_s = 60.0", "startup_timeout_s = 600.0")
    p = tmp_path / "hil.toml"
    p.write_text(text)
    return p


def _sim(args, hil_file):
    return subprocess.Popen([*TAILHOOK, "hil", *args, "--json", "--hil-file", str(hil_file)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _result(proc, timeout=300):
    out, err = proc.communicate(timeout=timeout)
    assert out, err.decode()[-2000:]
    return json.loads(out.decode().strip().splitlines()[-1])


@pytest.fixture(scope="module")
def builtin():
    cfg = load_config()
    summary, *_ = run_arrest(cfg, rom=load_rom(None, cfg))
    return summary


def _matches_builtin(res, ref):
    assert res["outcome"] == "stopped", res
    assert res["engaged"] and res["wire"] == ref["wire"]
    assert abs(res["t_engage_s"] - ref["t_engage_s"]) <= 0.02
    assert res["stopping_distance_m"] == pytest.approx(ref["stopping_distance_m"], rel=0.01)
    assert res["peak_hook_load_kN"] == pytest.approx(ref["peak_hook_load_kN"], rel=0.02)


def test_external_controller_over_zenoh_flies_to_a_trap_in_lockstep(tmp_path, builtin):
    hil_file = _settings_file(tmp_path)
    sim = _sim(["--link", "zenoh", "--lockstep"], hil_file)
    fc = subprocess.run([*FC, "--link", "zenoh", "--connect", "tcp/127.0.0.1:17447", "--hil-file", str(hil_file),
                         "--max-s", "240"], cwd=ROOT, capture_output=True, timeout=300)
    res = _result(sim)
    _matches_builtin(res, builtin)
    assert res["link_counters"]["controls"]["rejected"] == {}
    assert json.loads(fc.stdout)["answered"] >= res["sim_s"] / 0.004 - 1


def test_external_controller_over_the_px4_link_flies_to_a_trap_in_lockstep(tmp_path, builtin):
    hil_file = _settings_file(tmp_path)
    sim = _sim(["--link", "px4", "--lockstep"], hil_file)
    time.sleep(1.0)
    subprocess.run([*FC, "--link", "px4", "--port", "14560", "--hil-file", str(hil_file), "--max-s", "240"], cwd=ROOT,
                   capture_output=True, timeout=300)
    res = _result(sim)
    _matches_builtin(res, builtin)
    assert res["link_counters"]["heartbeats_received"] >= 1


def test_an_ardupilot_style_client_flies_to_a_trap_in_lockstep(tmp_path, builtin):
    """tools/reference_fc.py --link ardupilot: servo packets in the published format, the commands
    quantised to whole microseconds of PWM."""
    hil_file = _settings_file(tmp_path, ap_port=19003)
    sim = _sim(["--link", "ardupilot", "--lockstep"], hil_file)
    time.sleep(1.0)
    subprocess.run([*FC, "--link", "ardupilot", "--port", "19003", "--hil-file", str(hil_file), "--max-s", "240"],
                   cwd=ROOT, capture_output=True, timeout=300)
    res = _result(sim)
    _matches_builtin(res, builtin)
    assert res["link_counters"]["controls"]["rejected"] == {}


def _mav_client(port):
    """A MAVLink 2 client of the simulator's PX4 port, once the simulator listens."""
    os.environ["MAVLINK20"] = "1"
    from pymavlink import mavutil

    for _ in range(100):
        try:
            return mavutil.mavlink_connection(f"tcp:127.0.0.1:{port}", source_system=1, source_component=1, retries=0)
        except OSError:
            time.sleep(0.2)
    raise AssertionError(f"nothing listens on {port}")


def _pwm_command(hil, pwm):
    lo, hi = command_limits(load_config())
    cmd = []
    for name in ("elevator", "aileron", "rudder", "flap", "throttle"):
        ch, p_lo, p_hi, c_lo, c_hi = hil["ardupilot"][name]
        cmd.append(c_lo + (pwm[int(ch) - 1] - p_lo) / (p_hi - p_lo) * (c_hi - c_lo))
    return np.clip(np.array(cmd), lo, hi)


def test_an_ardupilot_style_client_drives_the_json_link(tmp_path):
    """Packets built from the published format, garbage, truncated, 32-channel, duplicate and
    restarted-counter packets among them; the replies are the plant's state stepped with the
    commands the PWM maps to (compared with the same plant stepped in this process)."""
    hil_file = _settings_file(tmp_path)
    sim = _sim(["--link", "ardupilot", "--lockstep", "--backend", "none", "--duration", "0.6"], hil_file)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.settimeout(0.2)
    pwm = [1500] * 16
    pwm[2], pwm[4] = 1620, 1300
    replies, n, t0 = [], 0, time.time()
    while sim.poll() is None and time.time() - t0 < 600:
        if n == 20:  # hostile and odd packets: none may stop the loop
            for junk in (b"", b"\x00", os.urandom(40), struct.pack("<HHI16H", MAGIC_16, 250, 1, *pwm)[:30],
                         struct.pack("<HHI16H", 999, 250, 1, *pwm), struct.pack("<HHI16H", MAGIC_16, 250, n, *pwm)):
                s.sendto(junk, ("127.0.0.1", 19002))
        packet = (struct.pack("<HHI32H", MAGIC_32, 250, n + 1, *pwm, *([1500] * 16)) if n % 2 else
                  struct.pack("<HHI16H", MAGIC_16, 250, n + 1, *pwm))
        s.sendto(packet, ("127.0.0.1", 19002))
        try:
            data, _ = s.recvfrom(4096)
        except socket.timeout:
            continue
        assert data.startswith(b"\n") and data.endswith(b"\n")
        replies.append(json.loads(data))
        n += 1
    res = _result(sim)
    assert res["outcome"] == "duration reached"
    c = res["link_counters"]
    assert c["controls"]["rejected"].get("malformed", 0) >= 4 and c["duplicates"] >= 1
    r = replies[-1]
    assert set(r) >= {"timestamp", "imu", "position", "velocity", "quaternion", "airspeed"}
    assert np.allclose(np.diff([x["timestamp"] for x in replies]), 0.004)
    plant = HilPlant(load_config())
    cmd = _pwm_command(load_hil_settings(hil_file), pwm)
    for _ in range(int(round(r["timestamp"] / plant.dt))):
        plant.step(cmd)
    np.testing.assert_allclose(r["position"], plant.truth[1:4], atol=1e-6)
    np.testing.assert_allclose(r["quaternion"], plant.truth[7:11], atol=1e-9)


def test_stale_controls_a_killed_controller_and_hostile_zenoh_messages(tmp_path):
    """Real time: the controller is killed mid-approach; garbage and NaN controls are published. The
    loop holds the last controls, says so, counts the rejects and runs to the end."""
    import zenoh

    hil_file = _settings_file(tmp_path, zenoh_port=17448)
    sim = _sim(["--link", "zenoh", "--backend", "none", "--duration", "6"], hil_file)
    fc = subprocess.Popen([*FC, "--link", "zenoh", "--connect", "tcp/127.0.0.1:17448", "--hil-file", str(hil_file)],
                          cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", '["tcp/127.0.0.1:17448"]')
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)
    state = session.declare_subscriber("tailhook/f1/state", zenoh.handlers.FifoChannel(8))
    deadline = time.time() + 600
    while state.try_recv() is None:
        assert sim.poll() is None and time.time() < deadline, "the simulator published no state"
        time.sleep(0.05)
    time.sleep(2.0)
    fc.kill()
    nan = {"schema": SCHEMA, "frame": 1, "elevator_rad": float("nan"), "aileron_rad": 0.0, "rudder_rad": 0.0,
           "flap_rad": 0.0, "throttle": 0.5}
    for junk in (b"\xff\xfe garbage", b'{"schema": "tailhook.hil/1", "frame"', json.dumps(nan).encode(),
                 json.dumps(dict(nan, elevator_rad=3.0)).encode()):
        session.put("tailhook/f1/controls", junk)
    res = _result(sim)
    try:
        session.close()
    except zenoh.ZError:  # the killed controller was a peer too
        pass
    assert res["outcome"] == "duration reached"
    assert res["stale_controls"]["episodes"] >= 1 and res["stale_controls"]["frames"] > 500
    rejected = res["link_counters"]["controls"]["rejected"]
    assert sum(rejected.values()) >= 4, rejected


def test_garbage_and_non_finite_controls_on_the_px4_link(tmp_path):
    hil_file = _settings_file(tmp_path, px4_port=14561)
    sim = _sim(["--link", "px4", "--lockstep", "--backend", "none", "--duration", "0.2"], hil_file)
    time.sleep(1.0)
    conn = _mav_client(14561)
    answered, t0 = 0, time.time()
    while sim.poll() is None and time.time() - t0 < 600:
        msg = conn.recv_match(type="HIL_SENSOR", blocking=True, timeout=0.5)
        if msg is None:
            continue
        if answered == 3:  # a truncated frame swallows what follows it, so it goes last (the loop sends again)
            conn.mav.hil_actuator_controls_send(msg.time_usec, [float("nan")] * 16, 129, 1)
            conn.mav.hil_actuator_controls_send(msg.time_usec, [5.0] * 16, 129, 1)
            conn.write(os.urandom(64))  # garbage
            conn.write(conn.mav.hil_actuator_controls_encode(msg.time_usec, [0.0] * 16, 129, 1).pack(conn.mav)[:20])
        conn.mav.hil_actuator_controls_send(msg.time_usec, [0.0, 0.0, 0.0, 0.6] + [0.0] * 12, 129, 1)
        answered += 1
    res = _result(sim)
    assert res["outcome"] == "duration reached", res
    rejected = res["link_counters"]["controls"]["rejected"]
    assert rejected.get("non-finite controls") == 1 and rejected.get("out of range") == 1, res["link_counters"]
    assert any(k.startswith("bad data") for k in rejected), rejected


def test_sigterm_ends_the_run_cleanly_with_its_summary(tmp_path):
    hil_file = _settings_file(tmp_path, zenoh_port=17449)
    sim = _sim(["--link", "zenoh", "--backend", "none"], hil_file)
    fc = subprocess.Popen([*FC, "--link", "zenoh", "--connect", "tcp/127.0.0.1:17449", "--hil-file", str(hil_file)],
                          cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for line in sim.stderr:  # the loop runs (and its handlers are in place) once it reports events
            if b"glide path captured" in line:
                break
        sim.send_signal(signal.SIGTERM)
        res = _result(sim, timeout=60)
    finally:
        fc.kill()
    assert res["outcome"] == "interrupted (SIGTERM)"
    assert res["timing"]["frames"] > 0 and res["sim_s"] > 0


class _BlowUpLink:
    """An in-process link that holds trim-like controls and, at t = 0.5 s, corrupts the airframe's
    velocity (what a physics blow-up looks like to the loop)."""
    name = "test"
    sensor_phase = 0

    def send(self, k, plant, imu, gps, state_due, link_due):
        if plant.t_s >= 0.5:
            plant.sim.state.x[3] = math.nan

    def receive(self, k, lockstep, timeout_s):
        return np.array([0.0, 0.0, 0.0, 0.0, 0.6]), time.monotonic_ns()

    def timing(self, report):
        pass

    def event(self, t_s, name, detail=""):
        pass

    def counters(self):
        return {}


def test_a_non_finite_state_halts_with_a_dump_of_the_last_frames(tmp_path):
    cfg = load_config()
    hil = load_hil_settings()
    dump = tmp_path / "dump.npz"
    res = run_hil(cfg, hil, _BlowUpLink(), None,
                  HilOptions(lockstep=True, duration_s=2.0, dump_path=str(dump), quiet=True), say=lambda m: None)
    assert res["outcome"] == "diverged"
    with np.load(dump, allow_pickle=False) as d:
        truth = d["truth"]
        assert truth.shape[0] > 100 and np.isfinite(truth[0]).all()
        assert list(d["channels"][:2]) == ["t_s", "north_m"]


LO, HI = command_limits(load_config())


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300))
def test_zenoh_controls_decoder_rejects_any_bytes_cleanly(raw):
    try:
        frame, cmd = decode_controls(raw, LO, HI)
    except PayloadError:
        return
    assert frame >= 0 and np.all(np.isfinite(cmd))


@settings(max_examples=300, deadline=None)
@given(st.one_of(st.binary(max_size=100), st.builds(lambda m, b: struct.pack("<H", m) + b,
                                                    st.sampled_from([MAGIC_16, MAGIC_32]), st.binary(max_size=80))))
def test_servo_decoder_rejects_any_bytes_cleanly(raw):
    try:
        rate, count, pwm = decode_servo(raw)
    except PacketError:
        return
    assert pwm.size in (16, 32)


def test_controls_out_of_range_or_of_another_schema_are_refused():
    ok = {"schema": SCHEMA, "frame": 3, "elevator_rad": 0.0, "aileron_rad": 0.0, "rudder_rad": 0.0, "flap_rad": 0.1,
          "throttle": 0.5}
    assert decode_controls(json.dumps(ok).encode(), LO, HI)[0] == 3
    for bad, what in ((dict(ok, schema="x/1"), "schema"), (dict(ok, throttle=9.0), "out of range"),
                      (dict(ok, frame=-1), "frame"), (dict(ok, flap_rad="0.1"), "number"), ([1, 2], "object")):
        with pytest.raises(PayloadError, match=what):
            decode_controls(json.dumps(bad).encode(), LO, HI)
    with pytest.raises(PayloadError, match="must be finite"):
        decode_controls(json.dumps(ok).replace("0.5", "NaN").encode(), LO, HI)


def test_px4_signing_refuses_unsigned_controls(tmp_path):
    """With a signing key the link takes only signed HIL_ACTUATOR_CONTROLS: the unsigned answers
    are refused (the loop sends the frame again) until the client signs."""
    key = "ab" * 32
    hil_file = _settings_file(tmp_path, px4_port=14562, extra=(('signing_key_hex = ""', f'signing_key_hex = "{key}"'),))
    sim = _sim(["--link", "px4", "--lockstep", "--backend", "none", "--duration", "0.1"], hil_file)
    conn = _mav_client(14562)
    unsigned, stamps, t0 = 0, [], time.time()
    while sim.poll() is None and time.time() - t0 < 600:
        msg = conn.recv_match(type="HIL_SENSOR", blocking=True, timeout=0.5)
        if msg is None:
            continue
        if unsigned == 3 and conn.mav.signing.secret_key is None:
            conn.setup_signing(bytes.fromhex(key), sign_outgoing=True)
        unsigned += conn.mav.signing.secret_key is None
        stamps.append(msg.time_usec)
        conn.mav.hil_actuator_controls_send(msg.time_usec, [0.0, 0.0, 0.0, 0.6] + [0.0] * 12, 129, 1)
    res = _result(sim)
    assert res["outcome"] == "duration reached", res
    assert unsigned == 3 and res["link_counters"]["controls"]["accepted"] >= 25
    assert len(set(stamps[:4])) == 1 and stamps[4] > stamps[3]  # frame 0 sent again until a signed answer came


class _SlowLink(_BlowUpLink):
    """Trim-like controls at once; frame 200 takes 5 ms (an overrun at 1 kHz)."""

    def send(self, k, plant, imu, gps, state_due, link_due):
        if k == 200:
            time.sleep(0.005)


def test_an_overrun_halts_the_run_when_the_policy_says_so():
    cfg = load_config()
    hil = load_hil_settings()
    hil["scheduler"]["overrun_policy"] = "halt"
    res = run_hil(cfg, hil, _SlowLink(), None, HilOptions(duration_s=1.0, quiet=True), say=lambda m: None)
    assert res["outcome"] == "overrun" and res["timing"]["overruns"] >= 1
    assert res["timing"]["frames"] <= 202  # at frame 200 at the latest (a busy machine may overrun sooner)
