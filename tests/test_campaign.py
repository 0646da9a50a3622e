"""Monte Carlo campaigns: the distributions drawn as specified, bad specifications refused, the gate
start, the CG shift's moment transfer, the outcome rules, the statistics' intervals, the same seed
giving the same table (1 or 2 workers), a killed campaign resumed to the table of a straight run,
and (slow) the full-order re-run of the worst landing agreeing with the ROM."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from fullorder.arrest import CHANNELS, COL
from hil.airframe.dynamics import airframe_wrench
from hil.airframe.model import build_airframe, hook_point_body, with_cg_shift
from hil.campaign.execute import chunks_of, read_table, run_campaign
from hil.campaign.landing import _skipped
from hil.campaign.spec import LIMITS, draw, load_campaign
from hil.campaign.statistics import campaign_statistics, exceedance, rate
from hil.cli import main
from hil.config import ConfigError, load_config
from hil.scenario.build import Gate
from hil.scenario.runs import run_approach
from rom.dataset import DatasetError

REPO = Path(__file__).resolve().parents[1]
SMALL = (REPO / "hil/campaign/campaigns/small.toml").read_text()


def _campaign_file(tmp_path, text: str) -> Path:
    path = tmp_path / "c.toml"
    path.write_text(text)
    return path


def _edit(tmp_path, old: str, new: str) -> Path:
    assert old in SMALL, old
    return _campaign_file(tmp_path, SMALL.replace(old, new))


# --- the specification -----------------------------------------------------------------------------

def test_each_distribution_draws_what_it_says():
    n, seed = 20000, 11
    x = draw("lineup_error_m", {"dist": "normal", "mean": 1.0, "std": 2.0}, n, seed)
    assert abs(x.mean() - 1.0) < 4 * 2.0 / math.sqrt(n) and abs(x.std() - 2.0) < 0.05
    u = draw("wod_speed_mps", {"dist": "uniform", "low": 5.0, "high": 12.0}, n, seed)
    assert u.min() >= 5.0 and u.max() <= 12.0 and stats.kstest(u, stats.uniform(5.0, 7.0).cdf).pvalue > 1e-3
    t = draw("glide_slope_error_m", {"dist": "truncated_normal", "mean": 0.0, "std": 1.5, "low": -1.0, "high": 2.0}, n, seed)
    assert t.min() >= -1.0 and t.max() <= 2.0
    assert stats.kstest(t, stats.truncnorm(-1 / 1.5, 2 / 1.5, 0.0, 1.5).cdf).pvalue > 1e-3
    spec = {"dist": "table", "x": [12000.0, 13500.0, 15000.0, 17000.0], "cdf": [0.0, 0.3, 0.8, 1.0]}
    m = draw("mass_kg", spec, n, seed)
    for xq, cq in zip(spec["x"], spec["cdf"]):  # the CDF through the table's points
        assert abs(np.mean(m <= xq) - cq) < 0.015
    e = draw("mass_kg", {"dist": "empirical", "values": [12000.0, 16000.0], "weights": [0.25, 0.75]}, n, seed)
    assert set(np.unique(e)) == {12000.0, 16000.0} and abs(np.mean(e == 16000.0) - 0.75) < 0.015
    assert np.array_equal(draw("mass_kg", spec, n, seed), m)  # same seed, same draws


def test_a_condition_dropped_leaves_the_others_draws_alone(tmp_path):
    base = load_campaign("small")
    path = tmp_path / "fewer.toml"
    path.write_text("\n".join(line for line in SMALL.splitlines() if not line.startswith("cg_shift_m")))
    fewer = load_campaign(str(path))
    assert "cg_shift_m" not in fewer.draws
    for k in fewer.draws:
        np.testing.assert_array_equal(fewer.draws[k], base.draws[k], err_msg=k)
    np.testing.assert_array_equal(fewer.environment_seeds, base.environment_seeds)


@pytest.mark.parametrize("old, new, message", [
    ('dist = "uniform", low = 5.0', 'dist = "weibull", low = 5.0', "'weibull' is not a distribution; allowed: normal"),
    ('dist = "uniform", low = 5.0', 'dist = ["uniform"], low = 5.0', "['uniform'] is not a distribution"),  # fuzzing
    ('lineup_error_m = { dist = "normal", mean = 0.0, std = 2.0 }',
     'lineup_error_m = { dist = "normal", mean = 0.0, std = 0.0 }', "standard deviation must be > 0"),
    ('lineup_error_m = { dist = "normal", mean = 0.0, std = 2.0 }',
     'lineup_error_m = { dist = "normal", mean = 0.0, std = 20.0 }', "outside the allowed range [-30, 30]"),
    ('low = 5.0, high = 12.0', 'low = 12.0, high = 5.0', "low 12 >= high 5"),
    ('low = 5.0, high = 12.0', 'low = 5.0, high = 40.0', "leave the allowed range [0, 30]"),
    ('cdf = [0.0, 0.3, 0.8, 1.0]', 'cdf = [0.0, 0.8, 0.3, 1.0]', "the CDF must rise from 0 to 1"),
    ('cdf = [0.0, 0.3, 0.8, 1.0]', 'cdf = [0.0, 0.3, 0.8]', "x and cdf of the same length"),
    ('weights = [0.75, 0.25]', 'weights = [0.75]', "give 2 weights >= 0"),
    ('values = ["reference", "firm"]', 'values = ["reference", "soft"]', "'soft' is not a controller"),
    ('lineup_error_m = { dist = "normal", mean = 0.0, std = 2.0 }',
     'lineup_error_m = { dist = "normal", mean = 0.0, sigma = 2.0 }', "takes mean, std; unknown ['sigma']; missing ['std']"),
    ('cg_shift_m = {', 'cg_offset_m = {', "key 'conditions.cg_offset_m': unknown condition; allowed: airspeed_error_mps"),
    ('landings = 24', 'landings = 0', "give a whole number of landings in [1, 1000000]"),
    ('chunk_landings = 4', '', "missing key 'chunk_landings'"),
    ('"guidance.path_gains" = { kp = 0.195, ki = 0.04, kd = 0.312 }', '"guidance.path_gain" = 1.0',
     "key 'controllers.firm.guidance.path_gain'"),
])
def test_a_bad_specification_is_refused_with_what_is_allowed(tmp_path, old, new, message):
    with pytest.raises(ConfigError) as err:
        load_campaign(str(_edit(tmp_path, old, new)), load_config())
    assert message in str(err.value)


def test_the_cli_reports_a_bad_campaign_and_exits_2(tmp_path, capsys):
    path = _edit(tmp_path, 'dist = "uniform", low = 5.0', 'dist = "gamma", low = 5.0')
    assert main(["campaign", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "'gamma' is not a distribution" in capsys.readouterr().err
    assert main(["campaign", "nonesuch", "--out", str(tmp_path / "o")]) == 2
    assert "not a shipped campaign (default, small)" in capsys.readouterr().err
    assert main(["campaign", "small", "--seed", "3", "--out", str(tmp_path / "o")]) == 2
    assert "--seed has no effect on a campaign" in capsys.readouterr().err


def test_the_shipped_default_campaign_has_1000_landings_inside_the_rom_training_ranges():
    c = load_campaign("default", load_config())
    assert c.landings >= 1000 and c.settings["confirm_worst"] == 10
    assert set(c.draws) == set(LIMITS) | {"controller"}
    assert 11500 <= c.draws["mass_kg"].min() and c.draws["mass_kg"].max() <= 17000
    assert np.abs(c.draws["weight_setting_error_kg"]).max() <= 900


# --- the landing -----------------------------------------------------------------------------------

def _calm():
    return (load_config().with_value("environment", "air_wake.enabled", False)
            .with_value("environment", "deck_motion.enabled", False))


def test_the_law_flies_the_gate_errors_out_before_the_threshold():
    cfg = _calm()
    v = cfg.scenario["approach"]["airspeed_mps"]
    level = run_approach(cfg).summary
    centred = run_approach(cfg, Gate(1389.0, 0.0, 0.0, v)).summary
    assert centred["outcome"] == "threshold"
    # the gate on the beam lands where the level start does (its glide-path capture settled long before)
    assert abs(centred["threshold_x_from_ramp_m"] - level["threshold_x_from_ramp_m"]) < 1.0
    off = run_approach(cfg, Gate(1389.0, 3.0, 6.0, v + 3.0))
    s = off.summary
    assert s["outcome"] == "threshold" and abs(s["threshold_lateral_m"]) < 0.5  # line-up: 6 m to under 0.5 m
    assert abs(s["threshold_x_from_ramp_m"] - level["threshold_x_from_ramp_m"]) < 3.0  # 3 m high flown out
    from hil.scenario.simulation import LOG
    log = off.log
    assert abs(log[0, LOG["airspeed_mps"]] - (v + 3.0)) < 0.1  # the gate's airspeed


def test_a_cg_shift_moves_the_points_and_transfers_the_aero_moment():
    cfg = load_config()
    shift = np.array([0.1, 0.02, -0.03])
    moved = with_cg_shift(cfg, shift)
    np.testing.assert_allclose(moved.aircraft["gear"]["nose_m"], np.array(cfg.aircraft["gear"]["nose_m"]) - shift)
    np.testing.assert_allclose(hook_point_body(moved.aircraft["hook"]), hook_point_body(cfg.aircraft["hook"]) - shift)
    a0, a1 = build_airframe(cfg), build_airframe(moved)
    x = np.zeros(13)
    x[3:6] = [68.0, 1.0, 12.0]
    x[6] = 1.0
    x[10:13] = [0.05, -0.02, 0.01]
    surfaces, wind = np.array([0.05, 0.02, -0.01, 0.1]), np.zeros(3)
    w0, w1 = np.zeros(6), np.zeros(6)
    airframe_wrench(a0, x, surfaces, 0.0, wind, np.zeros((3, 3)), np.zeros(6), w0)
    airframe_wrench(a1, x, surfaces, 0.0, wind, np.zeros((3, 3)), np.zeros(6), w1)
    np.testing.assert_allclose(w1[:3], w0[:3])
    np.testing.assert_allclose(w1[3:], w0[3:] + np.cross(-shift, w0[:3]), rtol=1e-12, atol=1e-9)


def test_hook_skip_against_bolter_by_where_the_hook_first_touched():
    hook_b = hook_point_body(load_config().aircraft["hook"])
    log = np.zeros((3, len(CHANNELS)))
    log[:, COL["quat_w"]] = 1.0
    log[:, COL["point_height_m"]] = [0.3, 0.0, 0.0]
    log[:, COL["x_m"]] = [50.0, 60.0, 70.0]  # the hook point touches first with the CG at 60 m
    assert _skipped(log, hook_b, last_wire_m=91.0)           # before the last wire: bounced over them
    assert not _skipped(log, hook_b, last_wire_m=60.0 + hook_b[0] - 1.0)  # past it: landed long
    log[:, COL["point_height_m"]] = 0.5
    assert not _skipped(log, hook_b, last_wire_m=91.0)       # never touched: flew over


# --- statistics ------------------------------------------------------------------------------------

def test_exceedance_and_rates_carry_exact_binomial_intervals():
    v = np.arange(1.0, 101.0)
    e = exceedance(np.append(v, np.nan))
    assert e["x"][0] == 1.0 and e["p"][0] == pytest.approx(0.99) and e["p"][-1] == 0.0
    i = e["x"].index(90.0)
    assert e["p"][i] == pytest.approx(0.10)
    ci = stats.binomtest(10, 100).proportion_ci(0.95, method="exact")
    assert (e["low"][i], e["high"][i]) == pytest.approx((ci.low, ci.high))
    assert e["low"][-1] == 0.0 and 0.0 < e["high"][-1] < 0.04  # none above the largest: still an upper bound
    r = rate(19, 24)
    assert r["rate"] == pytest.approx(19 / 24) and r["ci95"][0] < 19 / 24 < r["ci95"][1]


# --- running it ------------------------------------------------------------------------------------

def _tiny(tmp_path, landings=6, chunk=2) -> Path:
    return _campaign_file(tmp_path, SMALL.replace("landings = 24", f"landings = {landings}")
                          .replace("chunk_landings = 4", f"chunk_landings = {chunk}"))


def _same_table(a: dict, b: dict) -> None:
    for group in ("conditions", "results"):
        assert sorted(a[group]) == sorted(b[group])
        for k, v in a[group].items():
            if k != "wall_s":  # each landing's wall time: the only column that is not the physics'
                np.testing.assert_array_equal(v, b[group][k], err_msg=f"{group}/{k}")
    assert a["attrs"]["digest"] == b["attrs"]["digest"] and a["attrs"]["seed"] == b["attrs"]["seed"]


@pytest.fixture(scope="module")
def tiny_straight(tmp_path_factory):
    d = tmp_path_factory.mktemp("tiny")
    path = _tiny(d)
    cfg = load_config()
    table, flown = run_campaign(load_campaign(str(path), cfg), cfg, d / "out", workers=1, progress=False)
    assert flown == 6
    return path, read_table(table), table


def test_same_seed_same_table_with_one_or_two_workers(tiny_straight, tmp_path):
    path, first, _ = tiny_straight
    cfg = load_config()
    table, _ = run_campaign(load_campaign(str(path), cfg), cfg, tmp_path / "again", workers=2, progress=False)
    again = read_table(table)
    _same_table(first, again)
    a = first["attrs"]
    assert a["code_version"].startswith("0.1.0+src.") and set(a["versions"]) == {"numpy", "numba", "scipy", "h5py"}
    assert a["campaign"]["name"] == "small" and a["outcomes"][0] == "trap"
    res = first["results"]
    assert len(res["outcome"]) == 6 and np.all(res["sim_s"] > 15.0)  # gate to stop: the approach and the trap
    traps = res["outcome"] == 0
    assert traps.any() and np.all(res["peak_hook_load_10hz_kN"][traps] > 300.0)
    assert np.all(res["stopping_distance_m"][traps] > 60.0) and np.all(res["wire"][traps] >= 1)


def test_a_dask_cluster_gives_the_same_table(tiny_straight, tmp_path):
    from dask.distributed import LocalCluster

    path, first, _ = tiny_straight
    cfg = load_config()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        table, _ = run_campaign(load_campaign(str(path), cfg), cfg, tmp_path / "dask",
                                scheduler=cluster.scheduler_address, progress=False)
    _same_table(first, read_table(table))


def test_a_killed_campaign_resumes_to_the_table_of_a_straight_run(tiny_straight, tmp_path):
    path, straight, _ = tiny_straight
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "hil.cli", "campaign", str(path), "--out", str(out), "--workers", "1", "--confirm", "0",
           "--json"]
    proc = subprocess.Popen(cmd, cwd=REPO, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180.0
    while len(list((out / "chunks").glob("chunk-*.json"))) < 1:
        assert proc.poll() is None, "the campaign ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "landings.h5").exists()
    n_chunks = len(chunks_of(load_campaign(str(path))))
    assert len(list((out / "chunks").glob("chunk-*.json"))) < n_chunks
    (out / "chunks" / "chunk-00000.json").write_text('{"digest": "torn')  # a chunk cut short is run again
    again = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    summary = json.loads(again.stdout)
    assert summary["landings"] == 6 and summary["throughput"]["landings"] < 6 + 1
    _same_table(straight, read_table(out / "landings.h5"))
    for name in ("summary.md", "summary.json", "campaign_exceedance.png", "campaign_outcomes.png"):
        assert (out / name).stat().st_size > 0


def test_another_campaign_in_the_same_directory_is_refused(tiny_straight, tmp_path):
    cfg = load_config()
    d = tmp_path / "out"
    run_campaign(load_campaign(str(_tiny(tmp_path, landings=2)), cfg), cfg, d, progress=False)
    with pytest.raises(ConfigError, match="holds the results of another campaign"):
        run_campaign(load_campaign(str(_tiny(tmp_path, landings=3)), cfg), cfg, d, progress=False)


def test_a_file_that_is_not_a_table_is_refused(tmp_path):
    bad = tmp_path / "landings.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 64)
    with pytest.raises(DatasetError, match="not a readable HDF5 file"):
        read_table(bad)
    with pytest.raises(DatasetError, match="no campaign table here"):
        read_table(tmp_path / "missing.h5")


@pytest.mark.parametrize("edit, message", [
    (lambda fh: fh.attrs.__setitem__("campaign", '{"name": "torn'), "attribute 'campaign' missing or not JSON"),
    (lambda fh: fh.attrs.__setitem__("controllers", "[]"), "'controllers' must be a non-empty list"),
    (lambda fh: fh["results/outcome"].__setitem__(0, 99), "/results/outcome outside 0..7"),
    (lambda fh: fh["conditions/controller"].__setitem__(0, 5), "/conditions/controller outside 0..1"),
    (lambda fh: fh.__delitem__("results/wire"), "/results holds"),
])
def test_a_damaged_table_is_refused_naming_what_is_wrong(tiny_straight, tmp_path, edit, message):
    import h5py
    import shutil

    from hil.campaign.execute import TABLE_FILE

    path = tmp_path / TABLE_FILE
    shutil.copy(tiny_straight[2], path)
    with h5py.File(path, "r+") as fh:  # found by fuzzing: torn JSON attributes, indices out of range
        edit(fh)
    with pytest.raises(DatasetError, match=message.replace("(", r"\(").replace(".", r"\.")):
        read_table(path)


def test_statistics_of_a_table(tiny_straight):
    _, table, _ = tiny_straight
    s = campaign_statistics(table, worst=3)
    assert sum(s["outcomes"].values()) == 6 == s["landings"]
    hook = s["loads"]["peak_hook_load_10hz_kN"]
    assert hook["n"] == s["outcomes"]["trap"] and hook["max"] == pytest.approx(s["worst"][0]["results"]["peak_hook_load_10hz_kN"])
    loads = [w["results"]["peak_hook_load_10hz_kN"] for w in s["worst"]]
    assert loads == sorted(loads, reverse=True)
    assert s["worst"][0]["conditions"]["controller"] in ("reference", "firm")


@pytest.mark.slow
def test_the_full_order_rerun_of_the_worst_landing_agrees_with_the_rom(tiny_straight, tmp_path):
    from hil.campaign.confirm import confirm_worst

    path, table, _ = tiny_straight
    cfg = load_config()
    campaign = load_campaign(str(path), cfg)
    s = campaign_statistics(table, worst=1)
    (rec,) = confirm_worst(campaign, cfg, tmp_path, s["worst"], campaign.settings["confirm_tolerance"], progress=False)
    # (the wire may differ: here the ROM's hook takes wire 1 and the full-order one wire 2; the loads agree)
    assert rec["fullorder"]["outcome"] == "stopped" and not rec["fullorder_suspect"]
    assert rec["within_tolerance"], rec
    assert abs(rec["rom"]["stopping_distance_m"] - rec["fullorder"]["stopping_distance_m"]) < 0.5
