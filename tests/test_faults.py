"""Fault injection with real processes (hil/reliability/faults.py): each fault is survived and loses
no data. Each fault runs the `tailhook` command and the external reference controller as
subprocesses (10-30 s each on the 2-core machine); the disk-full fault mounts a tmpfs (as root, else
RLIMIT_FSIZE). Below them, the ArduPilot link's answers to a lossy UDP link, checked at the link
itself: a repeated servo packet is answered again, a late one is not taken for a restart."""

import socket
import struct
import time

import numpy as np
import pytest

from hil.config import load_config, load_hil_settings
from hil.links.ardupilot_link import MAGIC_16, RESTART_GAP_S, ArduPilotLink
from hil.reliability import faults
from hil.reliability.faults import FAULTS, run_faults
from hil.runtime.plant import HilPlant
from hil.runtime.session import command_limits


def _survives(name, tmp_path):
    res = FAULTS[name](tmp_path, say=lambda m: None)
    assert res["survived"] and res["data_lost"] is False, res["detail"]


@pytest.mark.slow  # about 25 s of real time
def test_the_controller_killed_mid_approach_and_restarted(tmp_path):
    _survives("fc_killed_restarted", tmp_path)


def test_the_controller_stalled_for_a_second(tmp_path):
    _survives("link_stalled_1s", tmp_path)


@pytest.mark.slow  # about 25 s of real time
def test_udp_loss_and_reordering_on_the_ardupilot_link_in_lockstep(tmp_path):
    _survives("udp_loss_reorder", tmp_path)


def test_a_local_sweep_worker_killed(tmp_path):
    _survives("sweep_worker_killed", tmp_path)


def test_a_dask_worker_killed(tmp_path):
    _survives("dask_worker_killed", tmp_path)


def test_the_disk_full_under_an_rrd_and_a_dataset(tmp_path):
    _survives("disk_full", tmp_path)


def test_sigterm_to_a_hil_run_recording_an_rrd(tmp_path):
    _survives("sigterm", tmp_path)


def test_sigterm_to_the_process_group_of_a_hil_run(tmp_path):
    _survives("sigterm_group", tmp_path)


def test_the_disk_full_under_a_hil_run_rrd(tmp_path):
    try:
        _survives("disk_full_hil_rrd", tmp_path)
    except RuntimeError as exc:  # the view's ring is in /dev/shm: RLIMIT_FSIZE cannot stand in for a tmpfs
        if "mounting one was refused" in str(exc):
            pytest.skip(str(exc))
        raise


def test_run_faults_gives_the_figure(tmp_path, monkeypatch):
    monkeypatch.setitem(faults.FAULTS, "ok", lambda work, say: {"survived": True, "data_lost": False, "detail": "x"})
    monkeypatch.setitem(faults.FAULTS, "lost", lambda work, say: {"survived": False, "data_lost": True, "detail": "y"})

    def broken(work, say):
        raise RuntimeError("could not be done")

    monkeypatch.setitem(faults.FAULTS, "broken", broken)
    fig = run_faults(tmp_path, ["ok", "lost", "broken"], say=lambda m: None)
    assert (fig["tried"], fig["survived"], fig["data_lost"]) == (3, 1, 1)
    assert [r["name"] for r in fig["faults"]] == ["ok", "lost", "broken"]
    assert fig["faults"][2]["survived"] is False and fig["faults"][2]["data_lost"] is None
    assert "could not be done" in fig["faults"][2]["detail"] and all(r["wall_s"] >= 0 for r in fig["faults"])
    with pytest.raises(ValueError, match="nonesuch"):
        run_faults(tmp_path, ["nonesuch"])


@pytest.fixture
def ardupilot():
    """An ArduPilot link on a free port, a client socket and a plant."""
    settings = load_hil_settings()
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        settings["ardupilot"]["port"] = s.getsockname()[1]
    cfg = load_config()
    link = ArduPilotLink(settings, *command_limits(cfg))
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.settimeout(1.0)
    yield link, client, ("127.0.0.1", settings["ardupilot"]["port"]), HilPlant(cfg)
    client.close()
    link.close()


def _servo(count, throttle_pwm=1500):
    pwm = [1500] * 16
    pwm[2] = throttle_pwm
    return struct.pack("<HHI16H", MAGIC_16, 250, count, *pwm)


def test_a_repeated_servo_packet_is_answered_again(ardupilot):
    """The client that sends the same frame again did not get the answer: in lockstep the loop's
    sending the frame again must reach it (before, the state was sent once and the run waited for
    an answer that could not come: `lockstep lost` on the first lost datagram)."""
    link, client, addr, plant = ardupilot
    client.sendto(_servo(1), addr)
    assert link.receive(0, True, 2.0) is not None
    link.send(0, plant, None, None, True, True)
    first = client.recv(65536)
    client.sendto(_servo(1), addr)  # the answer was lost: the same packet again
    assert link.receive(4, True, 0.2) is None  # no new controls: lockstep still waits for this frame's
    link.send(4, plant, None, None, False, True)  # the loop sends the frame it waits on again
    assert client.recv(65536) == first
    assert link.counters()["duplicates"] == 1 and link.counters()["controls"]["accepted"] == 1


def test_a_late_servo_packet_is_not_taken_for_a_restart(ardupilot):
    """A datagram overtaken on the way (a lower counter from the same client, soon after the last)
    is ignored and counted late; after RESTART_GAP_S of silence a lower counter is a restart."""
    link, client, addr, plant = ardupilot
    client.sendto(_servo(5, throttle_pwm=1600), addr)
    cmd, _ = link.receive(0, True, 2.0)
    newest = cmd.copy()
    link.send(0, plant, None, None, True, True)  # answered
    client.recv(65536)
    client.sendto(_servo(4, throttle_pwm=1200), addr)  # sent before 5, came after it
    time.sleep(0.05)
    cmd, _ = link.receive(4, False, 0.0)
    np.testing.assert_array_equal(cmd, newest)
    c = link.counters()
    assert c["controls"]["late"] == 1 and c["resets"] == 0
    time.sleep(RESTART_GAP_S + 0.05)
    client.sendto(_servo(1, throttle_pwm=1200), addr)  # SITL restarted: its counter starts again
    cmd, _ = link.receive(8, True, 2.0)
    assert cmd[4] < newest[4] and link.counters()["resets"] == 1
