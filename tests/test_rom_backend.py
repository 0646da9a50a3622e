"""The ROM backend in the simulator: `tailhook fly --backend rom` on an artifact, its envelope and
provenance report, the refusal of a missing or tampered artifact, and the validation's error
measures on known differences."""

import dataclasses
import json
import math

import h5py
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fullorder.arrest import CHANNELS, COL
from fullorder.elements.beam import max_stress_Pa
from hil.cli import main
from hil.config import load_config
from hil.scenario import rom_trap
from hil.scenario.arrest import handover_at_threshold
from hil.training import rom_geometry
from hil.validation import case_errors, validation_cases
from rom.artifact import save_artifact
from rom.features import INPUTS, OUTPUTS, ROMS
from rom.lumped.hook_stress import hook_end_forces_history, new_hook_stress_work

torch = pytest.importorskip("torch")

from rom.neural.network import LatentGRU  # noqa: E402


@pytest.fixture(scope="module")
def artifact(tmp_path_factory):
    """An untrained (random) neural artifact for this configuration, envelope from -1e3 to 1e3."""
    cfg = load_config()
    comps = {}
    for k, rom in enumerate(ROMS):
        torch.manual_seed(k)
        arrays = LatentGRU(len(INPUTS[rom]), len(OUTPUTS[rom]), 8, 12).export()
        n_in, n_out = len(INPUTS[rom]), len(OUTPUTS[rom])
        arrays.update(x_mean=np.zeros(n_in), x_std=np.ones(n_in) * 10.0, y_mean=np.zeros(n_out),
                      y_std=np.full(n_out, 1e3), x_min=np.full(n_in, -1e3), x_max=np.full(n_in, 1e3))
        comps[rom] = arrays
    meta = {"geometry": rom_geometry(cfg).to_meta(),
            "provenance": {"dataset": "none", "model_hash": "0" * 64, "dataset_hash": "0" * 64},
            "conditions_ranges": {"mass_kg": [10000.0, 20000.0], "engaging_speed_mps": [50.0, 60.0]}}
    path = tmp_path_factory.mktemp("rom") / "random.h5"
    save_artifact(path, "neural", comps, meta)
    return path


def test_fly_with_the_rom_backend_reports_backend_envelope_and_provenance(artifact, capsys):
    rc = main(["fly", "--scenario", "arrest", "--rom", str(artifact), "--json"])
    s = json.loads(capsys.readouterr().out)
    assert rc in (0, 1)
    assert s["backend"] == "rom" and s["rom"]["kind"] == "neural"
    assert s["rom"]["model_hash_match"] is False  # the artifact claims another full-order model
    # Table 5's 63.7 m/s is outside this artifact's 50-60 m/s: the conditions envelope says so.
    assert any("engaging_speed_mps" in line for line in s["rom"]["conditions_outside"])
    assert set(s["envelope"]) >= {"nose", "main_left", "main_right", "arrest", "frames_outside_total"}
    assert s["frames"] > 0 and s["energy_balance_error"] is None


def test_the_rom_traps_log_has_the_lumped_hooks_throat_pull_and_swing():
    """The ROM trap of the Table 5 case 2 m off the centreline logs the lumped hook's throat (on the
    hook at the logged airframe state, the shank swung by the logged angle), the cables' pull on it
    (its norm the hook load) and the swing, in the full-order log's channels and conventions; and the
    hook's stress inputs, whose beam end forces give back the logged stress row by row (what
    `tailhook validate` low-passes for the quasi-static stress)."""
    from hil.roms import load_rom
    from rom.lumped.hook import lumped_hook

    cfg = load_config()
    cfg = cfg.with_value("scenario", "arrest.lateral_offset_m", 2.0)
    res = rom_trap.run_trap_rom(cfg, handover_at_threshold(cfg), load_rom(None, cfg).model)
    log = res.log
    c = lambda k: log[:, COL[k]]  # noqa: E731
    pulled = c("hook_load_N") > 1e5
    assert pulled.sum() > 100
    pull = np.column_stack([c("hook_fx_N"), c("hook_fy_N"), c("hook_fz_N")])
    np.testing.assert_allclose(np.linalg.norm(pull, axis=1), c("hook_load_N"), rtol=1e-12, atol=1e-6)
    assert (c("hook_fx_N")[pulled] < 0.0).all()
    hook = lumped_hook(rom_trap.arrest_setup(cfg))
    rot = Rotation.from_quat(np.column_stack([c("quat_x"), c("quat_y"), c("quat_z"), c("quat_w")]))
    throat = np.column_stack([c("throat_x_m"), c("throat_y_m"), c("throat_z_m")])
    throat_b = rot.inv().apply(throat - np.column_stack([c("x_m"), c("y_m"), c("z_m")])) - hook.pivot_b
    arm = hook.throat_m - hook.yoke_m
    np.testing.assert_allclose(throat_b[:, 1], -arm * np.sin(c("hook_yaw_rad")), atol=1e-9)
    np.testing.assert_allclose(np.hypot(throat_b[:, 0], throat_b[:, 2]),
                               hook.yoke_m + arm * np.cos(c("hook_yaw_rad")), atol=1e-9)
    assert np.abs(c("hook_yaw_rad")[pulled]).max() > np.radians(0.5)
    ms = hook.stress
    ends = np.zeros((log.shape[0], ms.beams.length.size, 7))
    hook_end_forces_history(ms, new_hook_stress_work(ms), res.hook_stress_inputs, ends)
    again = [max_stress_Pa(ms.beams, ends[k]) for k in range(log.shape[0])]
    np.testing.assert_allclose(again, c("hook_stress_Pa"), rtol=1e-12, atol=1e-3)
    assert c("hook_stress_Pa")[pulled].min() > 1e7


def test_a_missing_or_tampered_artifact_is_refused(artifact, tmp_path, capsys):
    assert main(["fly", "--scenario", "arrest", "--rom", str(tmp_path / "nope.h5")]) == 2
    assert "ROM artifact error" in capsys.readouterr().err
    bad = tmp_path / "tampered.h5"
    bad.write_bytes(artifact.read_bytes())
    with h5py.File(bad, "r+") as fh:
        fh["components/arrest/b2"][0] += 1.0
    assert main(["fly", "--scenario", "arrest", "--rom", str(bad)]) == 2
    assert "checksum" in capsys.readouterr().err
    assert main(["fly", "--backend", "fullorder", "--rom", str(artifact)]) == 2
    assert "--rom is for --backend rom" in capsys.readouterr().err


def _case(t, hook, x_stop=70.0):
    log = np.zeros((t.size, len(CHANNELS)))
    log[:, COL["t_s"]] = t
    log[:, COL["hook_load_N"]] = hook
    s = {"outcome": "stopped", "engaged": True, "t_engage_s": 0.1, "t_stop_s": float(t[-1]),
         "peak_hook_load_kN": hook.max() / 1e3, "peak_hook_load_10hz_kN": hook.max() / 1e3,
         "stopping_distance_m": x_stop, "peak_nlg_kN": 300.0, "peak_mlg_left_kN": 400.0, "peak_mlg_right_kN": 400.0,
         "max_hook_stress_MPa": 600.0, "max_hook_stress_10hz_MPa": 400.0}
    return s, log


def test_validation_errors_measure_known_differences():
    t = np.linspace(0.0, 2.5, 2501)
    hook = 5e5 * np.sin(np.pi * np.clip(t - 0.1, 0.0, None) / 2.4) ** 2
    fom, _ = _case(t, hook)
    rom, rom_log = _case(t, 1.1 * hook, x_stop=71.4)
    rom["peak_mlg_left_kN"] = 420.0
    rom["max_hook_stress_10hz_MPa"] = 380.0
    e = case_errors(rom, rom_log, fom, t, hook)
    assert e["peak_hook_load_err"] == pytest.approx(0.1)
    assert e["stopping_distance_err"] == pytest.approx(0.02)
    assert e["gear_peak_err"] == pytest.approx(0.05)
    assert e["hook_stress_err"] == 0.0
    assert e["hook_stress_10hz_err"] == pytest.approx(0.05)
    window = t >= 0.1
    assert e["hook_load_nrmse"] == pytest.approx(np.sqrt(np.mean((0.1 * hook[window]) ** 2)) / hook.max())
    assert not e["diverged"]
    rom["outcome"] = "time limit"
    assert case_errors(rom, rom_log, fom, t, hook)["diverged"]


def test_the_hook_load_history_is_compared_up_to_the_earlier_stop():
    """A ROM with the full-order load that stops 10 ms early (its log ends there, the cable still
    holding 250 kN) or 10 ms late has no NRMSE; one that runs out of time short of the stop keeps
    the missing load as its error."""
    t = np.linspace(0.0, 2.5, 2501)
    hook = 5e5 * np.sin(np.pi * np.clip(t - 0.1, 0.0, None) / 2.4) ** 2 + 2.5e5 * (t > 0.1)
    fom, _ = _case(t, hook)
    early, early_log = _case(t[:-10], hook[:-10])
    assert case_errors(early, early_log, fom, t, hook)["hook_load_nrmse"] == 0.0
    t_late = np.linspace(0.0, 2.51, 2511)
    late, late_log = _case(t_late, np.interp(t_late, t, hook))
    assert case_errors(late, late_log, fom, t, hook)["hook_load_nrmse"] == pytest.approx(0.0, abs=1e-12)
    early["outcome"] = "time limit"
    e = case_errors(early, early_log, fom, t, hook)
    assert e["diverged"]
    missing = np.zeros(t.size)
    missing[-10:] = hook[-10:]
    window = t >= 0.1
    assert e["hook_load_nrmse"] == pytest.approx(np.sqrt(np.mean(missing[window] ** 2)) / hook[window].max())


def _one_beam(area_m2=2.5e-3):
    from fullorder.model import BeamSet
    one = np.ones(1)
    return BeamSet(np.zeros((1, 2), np.int64), one, 2e11 * area_m2 * one, one, one, one, np.eye(3)[None],
                   area_m2 * one, 1e-6 * one, 1e-6 * one, 2e-6 * one, 0.03 * one, 0.03 * one, np.zeros(1, bool))


def test_the_quasi_static_stress_filters_out_the_ringing_that_the_low_passed_stress_keeps():
    """A beam whose axial force rings at 300 Hz about a steady N0, swinging by up to twice N0 (its
    amplitude rising and falling over a second): low-passed at 10 Hz, its stress |N| / A keeps the
    rectified ringing's mean, at the largest swing (2 / pi) (sqrt(3) + pi / 6) N0 / A = 1.436 N0 / A;
    the stress of the low-passed force is N0 / A. The full-order form takes the same
    forces from snapshots split in segments (a duplicate time at the seam, a short last step)."""
    from fullorder.arrest import peak_stress_10hz_MPa, quasi_static_stress_MPa
    from hil.validation import fullorder_quasi_static_stress_MPa
    from rom.dataset import DatasetError

    beams, n0 = _one_beam(), 2.0e5
    dt = 1.0e-4
    t = np.arange(0.0, 1.0, dt)
    ends = np.zeros((t.size, 1, 7))
    ends[:, 0, 0] = n0 * (1.0 + 2.0 * np.sin(np.pi * t) ** 2 * np.sin(2.0 * np.pi * 300.0 * t))
    steady_MPa = n0 / beams.area[0] / 1e6
    rectified = 2.0 / np.pi * (math.sqrt(3.0) + math.pi / 6.0)
    assert peak_stress_10hz_MPa(np.abs(ends[:, 0, 0]) / beams.area[0], dt) == \
        pytest.approx(rectified * steady_MPa, rel=0.02)
    assert quasi_static_stress_MPa(beams, ends, dt) == pytest.approx(steady_MPa, rel=0.01)
    # Snapshots: every 1 ms in two segments sharing their seam's time, the last step 0.4 ms.
    k = np.r_[np.arange(0, 5000, 10), np.arange(4990, t.size, 10), t.size - 1]
    seam = 500
    arr = {"snapshots/0/t_s": t[k[:seam]], "snapshots/0/beam_force": ends[k[:seam]],
           "snapshots/1/t_s": t[k[seam:]], "snapshots/1/beam_force": ends[k[seam:]],
           "snapshots/1/u": np.zeros((k.size - seam, 3))}
    assert fullorder_quasi_static_stress_MPa(arr, beams) == pytest.approx(steady_MPa, rel=0.02)
    assert fullorder_quasi_static_stress_MPa({"t_s": t}, beams) is None
    with pytest.raises(DatasetError, match="2 beams' end forces, and the hook has 1"):
        fullorder_quasi_static_stress_MPa({"snapshots/0/t_s": t, "snapshots/0/beam_force": np.zeros((t.size, 2, 7))},
                                          beams)


def test_a_trap_that_blows_up_is_diverged_before_its_numbers_overflow():
    """An explicit step past its stability limit grows by orders of magnitude a frame, finite for
    tens of frames (the lumped gears at 1.5 ms substeps reached 1e300 N): past the speed of sound or
    100 MN of ground force the trap ends diverged; a trap's state and loads continue."""
    x13 = np.zeros(13)
    x13[3], x13[6] = 60.0, 1.0
    ev = np.full(6, np.nan)
    engaged = np.ones(1, np.int64)

    def outcome(x, wrench):
        return rom_trap.trap_outcome(0.5, x, wrench, engaged, ev.copy(), 1.0, 200.0)

    assert outcome(x13, np.array([-9.0e5, 1.0e4, 5.0e5, 0.0, 1.0e6, 0.0])) == rom_trap.CONTINUE
    assert outcome(x13, np.array([-2.0e8, 0.0, 0.0, 0.0, 0.0, 0.0])) == rom_trap.DIVERGED
    fast = x13.copy()
    fast[5] = 400.0
    assert outcome(fast, np.zeros(6)) == rom_trap.DIVERGED
    assert outcome(x13, np.array([np.nan, 0.0, 0.0, 0.0, 0.0, 0.0])) == rom_trap.DIVERGED


def test_validation_leaves_out_landings_whose_full_order_result_is_suspect():
    def run(kind, status, balance):
        return {"kind": kind, "status": status, "energy_balance_error": balance}
    man = {"runs": {"landing-0000": run("landing", "done", 3e-4), "landing-0001": run("landing", "done", -28.2),
                    "landing-0002": run("landing", "failed", None), "hook-0000": run("hook", "done", 1e-5),
                    "landing-0003": run("landing", "done", None)}}
    ids, excluded = validation_cases(man)
    assert ids == ["landing-0000", "landing-0003"]
    assert [x["run_id"] for x in excluded] == ["landing-0001"]
    assert "energy balance" in excluded[0]["reason"] and excluded[0]["energy_balance_error"] == -28.2


def test_the_gears_and_hooks_share_of_the_airframe_does_not_depend_on_the_pose():
    """The ROM backend builds it once per configuration: the body-frame mass and inertia that the
    ground components carry are the same at any handover pose."""
    cfg = load_config()
    h = handover_at_threshold(cfg)
    rom_trap._ATTACHED.clear()
    m1, i1 = rom_trap._attached_share(cfg, h)
    pose = dataclasses.replace(h.pose, attitude=Rotation.from_euler("ZYX", [0.3, 0.1, 0.2]).as_matrix(),
                               position=h.pose.position + np.array([5.0, 1.0, -0.3]))
    rom_trap._ATTACHED.clear()
    m2, i2 = rom_trap._attached_share(cfg, dataclasses.replace(h, pose=pose))
    assert m1 > 0.0 and m2 == pytest.approx(m1, rel=1e-12)
    np.testing.assert_allclose(i2, i1, rtol=0.0, atol=1e-9 * np.abs(i1).max())
