"""The rerun view: recordings read back with rerun's own reader (rerun.chunk.RrdReader) -- the
entities and timelines a fly run and a live HIL run hold, the loads in them against the run's
summary, the frames (the aircraft's pose continuous across the airborne-to-trap handover, in both
the batch and the live path), the staging call allocating nothing, and bad view options refused."""

import json
import math
import os
import time
from collections import defaultdict

import numpy as np
import pytest
from numba.core.runtime import rtsys
from rerun.chunk import RrdReader
from scipy.spatial.transform import Rotation

from hil.cli import main
from hil.config import load_config, load_hil_settings
from hil.links.builtin_link import BuiltinLink
from hil.roms import load_rom
from hil.runtime.loop import HilOptions, run_hil
from hil.control.reference_law import law_step, new_law_state
from hil.runtime.plant import AIRBORNE, TRAP, HilPlant
from hil.view.live import LiveView
from hil.view.recording import ViewError, ViewOptions
from hil.view.scene import Scene

POSE_HZ = 50.0


def _read(path):
    """entity path -> its temporal chunks, each {column name: values} (sim_time in ns)."""
    out = defaultdict(list)
    for chunk in RrdReader(path).stream():
        if chunk.is_static:
            continue
        b = chunk.to_record_batch()
        cols = {}
        for name in b.schema.names:
            if name in ("log_time", "log_tick", "rerun.controls.RowId"):
                continue
            col = b.column(name)
            cols[name] = (col.cast("int64") if name == "sim_time" else col).to_pylist()
        out[chunk.entity_path].append(cols)
    return out


def _column(rec, entity, component):
    """(t [s], values) of one component of an entity, in time order."""
    t, v = [], []
    for cols in rec[entity]:
        if component in cols:
            t += cols["sim_time"]
            v += cols[component]
    order = np.argsort(t, kind="stable")
    return np.array(t, dtype=float)[order] / 1e9, [v[i] for i in order]


def _poses(rec):
    t, v = _column(rec, "/world/aircraft", "Transform3D:translation")
    return t, np.array([p[0] for p in v])


def _scalars(rec, group):
    t, v = _column(rec, f"/plots/{group}", "Scalars:scalars")
    return t, np.array(v, dtype=float)


def _handover_jump_m(t, pos, t_threshold):
    """The pose's step across the threshold, less what the aircraft flies between the two samples."""
    i = np.searchsorted(t, t_threshold, side="right")
    a, b = i - 1, i
    v = (pos[a] - pos[a - 1]) / (t[a] - t[a - 1])
    return float(np.linalg.norm(pos[b] - (pos[a] + v * (t[b] - t[a]))))


@pytest.fixture(scope="module")
def fly_recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("view") / "fly.rrd"
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["fly", "--no-deck-motion", "--rrd", str(path), "--json"])
    assert code == 0
    return _read(str(path)), json.loads(buf.getvalue().strip().splitlines()[-1]), path


def test_a_fly_recording_holds_the_scene_the_series_and_the_events(fly_recording):
    rec, s, path = fly_recording
    assert not path.with_name(path.name + ".partial").exists()  # renamed whole when the recording closed
    for ent in ("/world/aircraft", "/world/aircraft/hook", "/world/aircraft/struts", "/world/trail",
                f"/world/deck/wires/{s['wire']}", "/plots/hook_load_kN", "/plots/gear_vertical_kN",
                "/plots/cable_tension_kN", "/plots/strut_stroke_m", "/plots/airspeed_mps", "/plots/controls_deg",
                "/events"):
        assert ent in rec, ent
    t, load = _scalars(rec, "hook_load_kN")
    assert load.max() == pytest.approx(s["peak_hook_load_kN"], rel=1e-9)
    _, tires = _scalars(rec, "gear_vertical_kN")
    assert tires.max(axis=0) == pytest.approx([s["peak_nlg_kN"], s["peak_mlg_left_kN"], s["peak_mlg_right_kN"]],
                                              rel=1e-9)
    texts = [x[0] for x in _column(rec, "/events", "TextLog:text")[1]]
    assert any(x.startswith(f"engaged wire {s['wire']}") for x in texts) and any(x.startswith("stopped") for x in texts)
    assert any(x.startswith("touchdown main left gear") for x in texts)


def test_the_fly_recordings_aircraft_is_where_the_run_put_it(fly_recording):
    rec, s, _ = fly_recording
    t, pos = _poses(rec)
    cfg = load_config()
    wires = cfg.carrier["wires"]["distance_from_ramp_m"]
    assert np.all(np.diff(t) > 0) and np.median(np.diff(t)) == pytest.approx(1.0 / POSE_HZ, rel=0.05)
    assert pos[0, 0] < -500.0 and pos[0, 2] > 20.0     # view frame: far aft of the ramp and above the deck
    # z up, y to port: at the stop the CG sits above the deck, the stopping distance past where it engaged.
    assert 0.5 < pos[-1, 2] < 4.0
    assert pos[-1, 0] - wires[s["wire"] - 1] == pytest.approx(s["stopping_distance_m"], abs=8.0)
    assert s["threshold_lateral_m"] == pytest.approx(-np.interp(s["t_threshold_s"], t, pos[:, 1]), abs=0.5)
    # The approach (level landing frame from the aim point) and the trap (landing-area frame) meet at
    # the threshold: with the deck still, the same place.
    assert _handover_jump_m(t, pos, s["t_threshold_s"]) < 0.05


def test_the_approach_cues_show_the_controller_on_the_glide_path_and_the_wire_it_caught(fly_recording):
    rec, s, _ = fly_recording
    t, glide = _scalars(rec, "glide_slope_deviation_deg")
    _, aoa = _scalars(rec, "aoa_indexer_deg")
    _, lineup = _scalars(rec, "lineup_deviation_m")
    _, wire = _scalars(rec, "wire_predicted")
    on_path = (t > 10.0) & (t < s["t_threshold_s"] - 3.0)  # the stabilised descent
    assert np.median(np.abs(glide[on_path])) < 0.3 and np.median(np.abs(aoa[on_path])) < 1.0
    assert np.median(np.abs(lineup[on_path])) < 1.0
    assert wire[-1, 0] == s["wire"]  # at the threshold the path points at the wire the hook then caught
    # The lens in the 3D scene: the ball's height on it follows the deviation (1.5 m a degree).
    tb, v = _column(rec, "/world/cues/meatball", "Points3D:positions")
    ball_z = np.array([p[0][2] for p in v])
    dev = np.interp(tb, t, glide[:, 0])
    assert np.allclose(ball_z - ball_z.mean(), 1.5 * (np.clip(dev, -2, 2) - np.clip(dev, -2, 2).mean()), atol=1e-6)


def _rom_cables(rec, scene, s):
    """The ROM's drawn purchase cables: (t [s], per time (2, n + 1) x of each side's nodes and the
    crosshead [m, landing-area frame])."""
    t, v = _column(rec, "/world/arresting_gear/cables", "LineStrips3D:strips")
    n = len(scene.purchase_rest_m)
    xs = []
    for strips in v:
        seg = np.array(strips)[:, :, 0].reshape(2, n, 2)  # side, segment, end
        xs.append(np.column_stack([seg[:, :, 0], seg[:, -1, 1]]))
    return t, np.array(xs)


def test_the_rom_trap_draws_its_purchase_cables_from_the_lumped_nodes(fly_recording):
    """From the engagement to the stop at the 3D rate: each side's nodes start at the wire on their
    rest places; at the stop the first node has moved toward the deck by the pendant's geometric
    payout sqrt(d^2 + l0^2) - l0 (d the run-out, l0 the half span) less its stretch, and the
    crosshead by a little less (the dampers' strokes and the line's stretch)."""
    rec, s, _ = fly_recording
    scene = Scene.from_config(load_config())
    t, x = _rom_cables(rec, scene, s)
    wire_x = scene.wires_x_m[s["wire"] - 1]
    assert t[0] == pytest.approx(s["t_engage_s"], abs=1.0 / POSE_HZ + 1e-9)
    assert t[-1] == pytest.approx(s["t_stop_s"], abs=1.0 / POSE_HZ + 1e-9)
    assert np.allclose(np.diff(t), 1.0 / POSE_HZ, atol=1e-6)
    rest = np.append(scene.purchase_rest_m, scene.purchase_rest_m[-1] + 2.0)
    assert np.allclose(x[0], wire_x + rest, atol=1.0)
    d, l0 = s["stopping_distance_m"], scene.sheave_half_span_m
    geometric = math.hypot(d, l0) - l0
    node0 = wire_x - x[-1, :, 0]
    assert node0 == pytest.approx([geometric, geometric], rel=0.05)
    crosshead = wire_x + rest[-1] - x[-1, :, -1]
    assert np.all((crosshead < node0) & (crosshead > 0.9 * node0))


def test_a_live_hil_recording_has_every_frame_and_a_continuous_pose(tmp_path):
    cfg = load_config()
    rom = load_rom(None, cfg)
    hil = load_hil_settings()
    hil["rates"]["link_divisor"] = 1  # the law at every frame, as the batch run flies it
    path = tmp_path / "hil.rrd"
    scene = Scene.from_config(cfg)
    view = LiveView(ViewOptions(rrd=str(path)), scene, 1e-3, ground_rom=rom.model)
    try:
        res = run_hil(cfg, hil, BuiltinLink(hil), rom, HilOptions(lockstep=True, quiet=True), say=lambda m: None,
                      view=view)
    finally:
        view.close()
    assert res["outcome"] == "stopped", res
    rec = _read(str(path))
    t_loop, loop_us = _scalars(rec, "loop_us")
    assert len(t_loop) == res["frames"] and np.all(np.isfinite(loop_us))  # every frame's scalars
    assert res["view"] == {"frames_staged": res["frames"], "frames_dropped": 0}
    t, load = _scalars(rec, "hook_load_kN")
    assert load.max() == pytest.approx(res["peak_hook_load_kN"], rel=1e-9)
    tp, pos = _poses(rec)
    assert len(tp) == pytest.approx(res["sim_s"] * POSE_HZ, abs=2)
    # Airborne, the pose comes from the NED truth and the moving deck; in the trap, from the trap's
    # landing-area frame fixed at the threshold: one place at the handover, deck motion and all.
    assert _handover_jump_m(tp, pos, res["t_threshold_s"]) < 0.05
    q = np.array([p[0] for p in _column(rec, "/world/aircraft", "Transform3D:quaternion")[1]])
    i = np.searchsorted(tp, res["t_threshold_s"], side="right")
    turn = (Rotation.from_quat(q[i]) * Rotation.from_quat(q[i - 1]).inv()).magnitude()
    assert math.degrees(turn) < 0.5
    texts = [x[0] for x in _column(rec, "/events", "TextLog:text")[1]]
    assert "glide path captured" in texts and any(x.startswith("engaged wire") for x in texts)
    assert {"touchdown nose gear", "touchdown main left gear", "touchdown main right gear"} <= set(texts)
    tc, xc = _rom_cables(rec, scene, res)  # the lumped cables from the staged rows, at the 3D rate once engaged
    assert tc[0] == pytest.approx(res["t_engage_s"], abs=1.0 / POSE_HZ + 1e-9) and len(tc) > 50
    assert np.allclose(np.diff(tc), 1.0 / POSE_HZ, atol=1e-6)
    assert np.all(np.diff(xc[:, :, 0], axis=0) <= 1e-6)  # the first nodes run toward the deck


def test_in_lockstep_a_stalled_logger_holds_the_loop_and_loses_no_frame(tmp_path):
    """The logger process stopped (SIGSTOP) for 3 s from the start: the lockstep loop, which would
    lap the 8 s ring in about a second, waits for it; every frame reaches the file."""
    import signal
    import threading

    cfg = load_config()
    hil = load_hil_settings()
    path = tmp_path / "stalled.rrd"
    view = LiveView(ViewOptions(rrd=str(path)), Scene.from_config(cfg), 1e-3)
    os.kill(view._proc.pid, signal.SIGSTOP)
    resume = threading.Timer(3.0, os.kill, (view._proc.pid, signal.SIGCONT))
    resume.start()
    try:
        t0 = time.monotonic()
        res = run_hil(cfg, hil, BuiltinLink(hil), None, HilOptions(lockstep=True, quiet=True), say=lambda m: None,
                      view=view)
        wall = time.monotonic() - t0
    finally:
        resume.join()
        view.close()
    assert res["outcome"] == "threshold" and wall > 2.5  # it waited for the logger
    assert res["view"] == {"frames_staged": res["frames"], "frames_dropped": 0}
    t_loop, _ = _scalars(_read(str(path)), "loop_us")
    assert len(t_loop) == res["frames"]


@pytest.mark.skipif(not hasattr(os, "SCHED_IDLE"), reason="SCHED_IDLE is Linux's")
def test_the_logger_starts_beside_busy_cores_and_then_runs_every_thread_at_idle_priority(tmp_path):
    """A spinning process on every core: the logger still starts (at SCHED_IDLE from its first line
    it had not after 120 s), and once ready every one of its threads, rerun's included, is
    SCHED_IDLE."""
    import subprocess
    import sys

    scene = Scene.from_config(load_config())
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 1)]
    try:
        t0 = time.monotonic()
        view = LiveView(ViewOptions(rrd=str(tmp_path / "busy.rrd")), scene, 1e-3)
        started_s = time.monotonic() - t0
        tasks = os.listdir(f"/proc/{view._proc.pid}/task")
        policies = [os.sched_getscheduler(int(tid)) for tid in tasks]
    finally:
        for hog in hogs:  # before the close: an idle logger flushes only once the cores are free
            hog.kill()
            hog.wait()
    view.close()
    assert started_s < 60.0
    assert len(tasks) > 1 and policies == [os.SCHED_IDLE] * len(tasks)


def _stage_allocations(view, plant, cmd, frames=1000):
    allocs = 0
    for _ in range(frames):
        plant.step(cmd)
        before = rtsys.get_allocation_stats().alloc
        view.stage(plant, cmd)
        allocs += rtsys.get_allocation_stats().alloc - before
    return allocs


def test_staging_a_frame_allocates_nothing(tmp_path):
    """Airborne and in the trap (the lumped cables staged too)."""
    cfg = load_config()
    rom = load_rom(None, cfg)
    plant = HilPlant(cfg, rom)
    cmd = plant.trim_cmd.copy()
    law_st = new_law_state()
    view = LiveView(ViewOptions(rrd=str(tmp_path / "a.rrd")), Scene.from_config(cfg), plant.dt, ground_rom=rom.model)
    try:
        view.stage(plant, cmd)
        assert _stage_allocations(view, plant, cmd) == 0
        assert view.count[0] == 1001  # K_STAGED
        while plant.phase == AIRBORNE:  # the built-in law to the threshold
            law_step(plant.sim.law, law_st, plant.obs, plant.dt, cmd)
            plant.step(cmd)
        view.stage(plant, cmd)
        assert plant.phase == TRAP and _stage_allocations(view, plant, cmd) == 0
    finally:
        view.close()


@pytest.mark.parametrize("opts, words", [
    (ViewOptions(view=True, web=True), "choose one viewer"),
    (ViewOptions(web=True, web_port=70000), "--web-port 70000"),
    (ViewOptions(rrd="/no/such/dir/x.rrd"), "directory does not exist"),
    (ViewOptions(rrd="x.rrd", pose_hz=0.0), "--view-rate 0"),
])
def test_bad_view_options_are_refused_with_what_is_wrong(opts, words):
    with pytest.raises(ViewError, match=words):
        opts.check()


def test_a_recording_of_several_approaches_is_refused(capsys):
    assert main(["fly", "--seeds", "2", "--rrd", "x.rrd"]) == 2
    assert "leave out --seeds" in capsys.readouterr().err


@pytest.mark.slow
def test_the_full_order_cables_are_drawn_from_the_models_nodes(tmp_path):
    """fly --backend fullorder: the pendant spans its sheaves at the start, and while engaged the
    drawn cable passes through the hook's throat (the full-order throat of the trap log)."""
    import contextlib
    import io

    path = tmp_path / "fo.rrd"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["fly", "--scenario", "arrest", "--backend", "fullorder", "--rrd", str(path), "--json"]) == 0
    rec = _read(str(path))
    t, strips = _column(rec, "/world/arresting_gear/cables", "LineStrips3D:strips")
    cfg = load_config()
    x_wire = cfg.carrier["wires"]["distance_from_ramp_m"][0]
    half = 0.5 * cfg.arresting_gear["pendant"]["sheave_span_m"]
    first = np.array([p for s in strips[0] for p in s])
    on_deck = first[first[:, 2] > -0.5]
    assert on_deck[:, 1].min() == pytest.approx(-half, abs=0.6) and on_deck[:, 1].max() == pytest.approx(half, abs=0.6)
    assert np.allclose(on_deck[:, 0], x_wire, atol=0.6)
    # While engaged, the hook's point (the pose and the hook's angle) lies on the drawn cable.
    tp, pos = _poses(rec)
    tw, wires = _column(rec, "/world/deck/wires/1", "LineStrips3D:strips")
    k = len(t) // 2
    j = int(np.argmin(np.abs(tw - t[k])))
    tip = np.array(wires[j][0][1])  # the engaged wire's strip: port sheave, hook point, starboard sheave
    pts = np.array([p for s in strips[k] for p in s])
    assert np.min(np.linalg.norm(pts - tip, axis=1)) < 0.6
