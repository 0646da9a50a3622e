"""The commands print the JSON they promise and write the plots they are asked for."""

import json

from hil.cli import main


def test_trim_json_and_plots(tmp_path, capsys):
    assert main(["trim", "--json", "--plots", str(tmp_path)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["converged"] is True
    assert set(s["final"]) == {"airspeed_mps", "roll_deg", "pitch_deg", "p_dps", "q_dps", "r_dps", "climb_rate_mps"}
    assert (tmp_path / "trim_fig8.png").stat().st_size > 10_000


def test_fly_json_and_plots(tmp_path, capsys):
    assert main(["fly", "--backend", "none", "--json", "--no-wake", "--no-deck-motion", "--plots", str(tmp_path)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert set(s["approach"]) == {"airspeed_mps", "sink_rate_mps", "glide_deg", "aoa_deg", "pitch_deg"}
    for key in ("t_threshold_s", "hook_to_ramp_m", "wall_s", "sim_s"):
        assert isinstance(s[key], float)
    assert {p.name for p in tmp_path.glob("*.png")} == {"approach_fig11.png", "approach_fig13.png"}


def test_bench_approach_json(capsys):
    assert main(["bench", "approach", "--json", "--repeats", "1", "--no-wake"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["realtime_factor"] > 0.0


def test_arrest_scenario_needs_a_ground_backend(capsys):
    assert main(["fly", "--scenario", "arrest", "--backend", "none"]) == 2
    assert "needs a ground backend" in capsys.readouterr().err


def test_a_hook_that_does_not_fit_is_a_configuration_error(tmp_path, capsys):
    from hil.config import DATA_DIR

    text = (DATA_DIR / "hook.toml").read_text().replace("y_frame_length_m = 1.0", "y_frame_length_m = 2.5")
    (tmp_path / "hook.toml").write_text(text)
    assert main(["fly", "--scenario", "arrest", "--hook-file", str(tmp_path / "hook.toml")]) == 2
    assert "hook" in capsys.readouterr().err


def test_the_validation_an_artifact_keeps_is_what_train_prints():
    """`tailhook train --heldout` prints the validation it keeps in the artifact (it once lacked the
    landings left out, and the command failed after writing the artifact)."""
    from hil.cli import _validation_text
    from hil.training import validation_record

    errors = {"peak_hook_load_err": 0.1, "peak_hook_load_10hz_err": 0.02, "stopping_distance_err": 0.001,
              "hook_load_nrmse": 0.04, "gear_peak_err": 0.05, "hook_stress_err": 0.2, "hook_stress_10hz_err": 0.08}
    report = {"dataset": "DATA/heldout", "worst": {**errors, "diverged": 0}, "median": {**errors, "diverged": 0},
              "excluded": [{"run_id": "landing-0009", "energy_balance_error": 0.3, "reason": "suspect"}],
              "speed": [{"run_id": "landing-0000", "fullorder_wall_s": 80.0, "rom_wall_s": 0.05, "speedup": 1600.0}],
              "speedup_vs_fullorder": 1600.0, "model_hash": "x",
              "cases": [{"run_id": "landing-0000", "errors": {**errors, "diverged": False}, "rom": {}}]}
    text = _validation_text(validation_record(report))
    assert "left out landing-0009" in text and "1600x" in text and "hook-load NRMSE" in text
