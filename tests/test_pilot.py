"""The pilot in the loop: each stick source read as mapped (the keyboard and a gamepad through SDL's
event queue with the dummy video driver and scripted events, MAVLink MANUAL_CONTROL from a ground
station's socket), the stick moving the surfaces as its mode says, the DLC mode holding the glide
path with the stick released, the wave-off, and a pass flown to a trap with its debrief."""

import math
import os
import socket
import time

import numpy as np
import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

from hil.config import load_config, load_hil_settings  # noqa: E402
from hil.control.interface import (CMD_AILERON, CMD_ELEVATOR, CMD_FLAP, CMD_THROTTLE, OBS_AIM_HEIGHT, OBS_AIM_HEIGHT_RATE,  # noqa: E402
                                   OBS_ALPHA, OBS_CLIMB_RATE, OBS_P, OBS_Q, OBS_RANGE, OBS_RANGE_RATE)
from hil.control.reference_law import law_step  # noqa: E402
from hil.pilot.inputs import ManualControlInput, PygameInput  # noqa: E402
from hil.pilot.link import PilotLink  # noqa: E402
from hil.pilot.modes import N_STICK, P_GAMMA, P_H_REF, pilot_step, STICK_PITCH, STICK_ROLL, STICK_THROTTLE, STICK_YAW, glide_path_error_m  # noqa: E402
from hil.roms import load_rom  # noqa: E402
from hil.runtime.loop import HilOptions, run_hil  # noqa: E402
from hil.runtime.plant import ENDED, HilPlant  # noqa: E402
from hil.runtime.session import command_limits  # noqa: E402


def _settings(mode="dlc"):
    s = load_hil_settings()
    s["pilot"]["mode"] = mode
    return s


class _Scripted:
    """A stick moved by a function of the plant's time: script(t) -> (stick, waveoff)."""

    def __init__(self, script, plant_ref):
        self.script, self.plant_ref = script, plant_ref
        self.stick, self.waveoff = np.zeros(N_STICK), False
        self.counters = {}

    def poll(self):
        stick, waveoff = self.script(self.plant_ref[0].t_s if self.plant_ref else 0.0)
        self.stick[:] = stick
        self.waveoff = self.waveoff or waveoff

    def close(self):
        pass


def test_the_keyboard_moves_the_stick_as_mapped():
    import pygame

    src = PygameInput("keyboard", _settings()["pilot"])
    try:
        for key in (pygame.K_DOWN, pygame.K_RIGHT, pygame.K_x):
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key))
        for _ in range(2):
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_w))
        src.poll()
        assert src.stick[STICK_PITCH] == 0.5 and src.stick[STICK_ROLL] == 0.5 and src.stick[STICK_YAW] == 0.5
        assert src.stick[STICK_THROTTLE] == pytest.approx(0.1) and not src.waveoff
        pygame.event.post(pygame.event.Event(pygame.KEYUP, key=pygame.K_DOWN))
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP))
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_SPACE))
        src.poll()
        assert src.stick[STICK_PITCH] == -0.5 and src.waveoff
    finally:
        src.close()


def test_a_gamepad_moves_the_stick_as_mapped():
    import pygame

    src = PygameInput("gamepad", _settings()["pilot"])
    try:
        ev = lambda axis, value: pygame.event.Event(pygame.JOYAXISMOTION, axis=axis, value=value, joy=0,  # noqa: E731
                                                   instance_id=0)
        for e in (ev(1, 0.8), ev(0, -1.0), ev(3, 0.03)):  # pitch back, roll full left, yaw inside the deadband
            pygame.event.post(e)
        src.poll()
        assert src.stick[STICK_PITCH] == pytest.approx((0.8 - 0.05) / 0.95)
        assert src.stick[STICK_ROLL] == -1.0 and src.stick[STICK_YAW] == 0.0
        pygame.event.post(pygame.event.Event(pygame.JOYBUTTONDOWN, button=0, joy=0, instance_id=0))
        src.poll()
        assert src.waveoff
    finally:
        src.close()


def _free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_mavlink_manual_control_moves_the_stick_and_hostile_datagrams_are_refused():
    from pymavlink import mavutil

    ps = _settings()["pilot"]
    ps["mavlink_port"] = _free_udp_port()
    src = ManualControlInput(ps)
    gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{ps['mavlink_port']}", source_system=255)
    raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        raw.sendto(b"\xfd\x09garbage\x00\xff" * 3, ("127.0.0.1", ps["mavlink_port"]))
        gcs.mav.manual_control_send(1, 5000, 0, 500, 0, 0)      # x out of range: refused
        gcs.mav.manual_control_send(1, -500, 250, 700, -1000, 0)  # stick back half, right a quarter
        t_end = time.time() + 5.0
        while src.counters["accepted"] < 1 and time.time() < t_end:
            src.poll()
            time.sleep(0.01)
        assert src.stick[STICK_PITCH] == 0.5 and src.stick[STICK_ROLL] == 0.25
        assert src.stick[STICK_THROTTLE] == 0.7 and src.stick[STICK_YAW] == -1.0 and not src.waveoff
        assert src.counters["rejected"] >= 1
        gcs.mav.manual_control_send(1, 0, 0, 500, 0, 1)          # button 0: wave-off
        t_end = time.time() + 5.0
        while not src.waveoff and time.time() < t_end:
            src.poll()
            time.sleep(0.01)
        assert src.waveoff
    finally:
        raw.close()
        gcs.close()
        src.close()


def _fly(plant, link, seconds, law=None):
    """Step plant for `seconds`: with the built-in law (law given) or the pilot link."""
    cmd = plant.trim_cmd.copy()
    law_st = None
    if law is not None:
        from hil.control.reference_law import new_law_state

        law_st = new_law_state()
    k0 = plant.frames
    for k in range(k0, k0 + int(round(seconds / plant.dt))):
        if law is not None:
            law_step(law, law_st, plant.obs, plant.dt, cmd)
        else:
            link.send(k, plant, None, None, False, k % link.link_div == 0)
            cmd[:] = link.receive(k, True, 0.0)[0]
        plant.step(cmd)
        if plant.phase == ENDED:
            break
    return cmd


def _calm():
    return (load_config().with_value("environment", "air_wake.enabled", False)
            .with_value("environment", "deck_motion.enabled", False))


@pytest.mark.parametrize("axis, obs_rate, surface, sense", [
    (STICK_PITCH, OBS_Q, CMD_ELEVATOR, -1.0),   # back stick: nose-up rate, trailing edge up
    (STICK_ROLL, OBS_P, CMD_AILERON, None),     # right stick: right roll rate
])
def test_direct_mode_stick_moves_the_surfaces_and_commands_the_rate(axis, obs_rate, surface, sense):
    cfg = _calm()
    plant = HilPlant(cfg)
    stick = np.zeros(N_STICK)
    stick[STICK_THROTTLE] = plant.trim_cmd[CMD_THROTTLE] / command_limits(cfg)[1][CMD_THROTTLE]
    ref = [plant]
    src = _Scripted(lambda t: (stick, False), ref)
    link = PilotLink(_settings("direct"), float(command_limits(cfg)[1][CMD_THROTTLE]), source=src, say=lambda m: None)
    trim = plant.trim_cmd.copy()
    _fly(plant, link, 0.5)
    assert abs(plant.obs[obs_rate]) < 0.01  # neutral stick: rates held near zero
    stick[axis] = 0.5
    cmd = _fly(plant, link, 1.0)
    limit = plant.sim.law.rate_limits[0 if axis == STICK_PITCH else 1]
    assert plant.obs[obs_rate] == pytest.approx(0.5 * limit, rel=0.25)  # the rate commanded, as mapped
    if sense is not None:
        assert (cmd[surface] - trim[surface]) * sense > 0.0
    else:
        assert cmd[surface] != trim[surface]


def test_dlc_mode_holds_the_glide_path_with_the_stick_released():
    """Released on the glide path: the hook stays on the path the mode holds, the autothrottle keeps
    the AoA on-speed."""
    cfg = _calm()
    plant = HilPlant(cfg)
    _fly(plant, None, 16.0, law=plant.sim.law)  # the built-in law to the glide path
    beam = plant.sim.model.beam_tan
    assert abs(glide_path_error_m(plant.obs, beam)) < 0.3
    src = _Scripted(lambda t: (np.zeros(N_STICK), False), [plant])
    link = PilotLink(_settings("dlc"), float(command_limits(cfg)[1][CMD_THROTTLE]), source=src, say=lambda m: None)
    errors, tracking, alpha = [], [], []
    for _ in range(30):  # 6 s, the stick released
        _fly(plant, link, 0.2)
        errors.append(glide_path_error_m(plant.obs, beam))
        tracking.append(link.pst.path[P_H_REF] - plant.obs[OBS_AIM_HEIGHT])
        alpha.append(plant.obs[OBS_ALPHA] - plant.sim.law.alpha_cmd)
    assert plant.obs[OBS_RANGE] > 50.0  # still on the approach
    assert max(abs(e) for e in errors) < 0.5, errors
    assert max(abs(e) for e in tracking) < 0.15, tracking  # the hook on the path the mode holds
    assert max(abs(a) for a in alpha) < math.radians(0.3), alpha  # the autothrottle holding the AoA on-speed
    assert link.pst.path[P_GAMMA] == pytest.approx(math.atan(beam), abs=math.radians(0.2))


def test_dlc_mode_autothrottle_answers_the_angle_of_attack_and_the_attitude_the_path():
    """Magic Carpet's split: an AoA above on-speed (slow) adds throttle, below takes it off; a hook
    below its path reference raises the nose, above lowers it; neither moves the other's effector."""
    plant = HilPlant(_calm())
    _fly(plant, None, 10.0, law=plant.sim.law)
    link = PilotLink(_settings("dlc"), float(command_limits(plant.cfg)[1][CMD_THROTTLE]),
                     source=_Scripted(lambda t: (np.zeros(N_STICK), False), [plant]), say=lambda m: None)

    def commands(d_alpha_rad, d_height_m):
        link._new_pass(plant)
        obs, cmd = plant.obs.copy(), plant.trim_cmd.copy()
        for _ in range(2):  # the first call starts the path reference where the hook is
            pilot_step(link.law, link.law_st, link.params, link.pst, obs, np.zeros(N_STICK), plant.dt, cmd)
            obs[OBS_ALPHA] += d_alpha_rad
            obs[OBS_AIM_HEIGHT] += d_height_m
            d_alpha_rad = d_height_m = 0.0
        return cmd.copy()

    base = commands(0.0, 0.0)
    slow, fast = commands(math.radians(1.0), 0.0), commands(math.radians(-1.0), 0.0)
    assert slow[CMD_THROTTLE] > base[CMD_THROTTLE] + 0.5 * math.radians(1.0) * 40.0 > fast[CMD_THROTTLE] + 0.5
    assert slow[CMD_FLAP] == pytest.approx(base[CMD_FLAP], abs=1e-12)
    low, high = commands(0.0, -1.0), commands(0.0, 1.0)
    assert low[CMD_FLAP] > base[CMD_FLAP] > high[CMD_FLAP]       # DLC: more lift when low
    assert low[CMD_ELEVATOR] < base[CMD_ELEVATOR] < high[CMD_ELEVATOR]  # trailing edge up (nose up) when low
    assert low[CMD_THROTTLE] == pytest.approx(base[CMD_THROTTLE], abs=1e-12)


def test_a_wave_off_climbs_away_at_full_throttle_and_is_debriefed():
    cfg = _calm()
    plant = HilPlant(cfg)
    _fly(plant, None, 16.0, law=plant.sim.law)
    t_wave = plant.t_s + 1.0
    src = _Scripted(lambda t: (np.zeros(N_STICK), t >= t_wave), [plant])
    hi = float(command_limits(cfg)[1][CMD_THROTTLE])
    msgs = []
    link = PilotLink(_settings("dlc"), hi, source=src, say=msgs.append)
    cmd = _fly(plant, link, 5.0)
    assert cmd[CMD_THROTTLE] == hi and plant.obs[OBS_CLIMB_RATE] > 0.5
    _fly(plant, link, 60.0)
    link.close()
    assert plant.outcome == "bolter" and link.debriefs[0]["outcome"] == "wave-off"
    assert link.debriefs[0]["waveoff_t_s"] == pytest.approx(t_wave, abs=0.03)
    assert any(m.startswith("debrief: wave-off") for m in msgs)


def test_a_pilot_flies_a_dlc_pass_to_a_trap_and_gets_a_debrief():
    """The scripted pilot pushes the path over onto the glide slope where the beam meets the level
    path (the mode's path rate for the beam's angle), then flies the meatball (stick against the
    glide-slope error and its rate); the ROM trap catches a wire."""
    cfg = _calm()
    rom = load_rom(None, cfg)
    hil = _settings("dlc")
    hil["rates"]["link_divisor"] = 1
    state = {"push_until": None}
    plants = []

    class _Capture(_Scripted):
        def poll(self):
            p = self.plant_ref[0] if self.plant_ref else None
            self.stick[:] = 0.0
            if p is None:
                return
            obs = p.obs
            if state["push_until"] is None and obs[OBS_RANGE] * p.sim.model.beam_tan <= obs[OBS_AIM_HEIGHT]:
                state["push_until"] = p.t_s + math.atan(p.sim.model.beam_tan) / math.radians(hil["pilot"]["gamma_rate_dps"])
            if state["push_until"] is not None and p.t_s < state["push_until"]:
                self.stick[STICK_PITCH] = -1.0
            elif state["push_until"] is not None:  # then fly the ball: push when high (and going high)
                beam = p.sim.model.beam_tan
                rate = obs[OBS_AIM_HEIGHT_RATE] - obs[OBS_RANGE_RATE] * beam
                self.stick[STICK_PITCH] = min(1.0, max(-1.0, -0.1 * glide_path_error_m(obs, beam) - 0.5 * rate))

    class _Link(PilotLink):
        def send(self, k, plant, *a):
            if not plants or plants[0] is not plant:
                plants[:] = [plant]
            super().send(k, plant, *a)

    link = _Link(hil, float(command_limits(cfg)[1][CMD_THROTTLE]), source=_Capture(None, plants), say=lambda m: None)
    res = run_hil(cfg, hil, link, rom, HilOptions(lockstep=True, quiet=True), say=lambda m: None)
    link.close()
    d = link.debriefs[0]
    assert res["outcome"] == "stopped", (res, d)
    assert d["outcome"] == f"wire {res['wire']}"
    assert d["glide_slope_rms_m"] < 2.5 and d["lineup_rms_m"] < 0.5  # the push-over onto the beam included
    assert 1.0 < d["sink_rate_at_touchdown_mps"] < 5.0
    assert d["peak_hook_load_kN"] == pytest.approx(res["peak_hook_load_kN"])
