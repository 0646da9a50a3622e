"""Training-data sweeps: the small sweep end to end on local processes and on a Dask cluster (same
data), resume after a real kill, corrupt run files found and re-run, bad sweep files rejected."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from fullorder.arrest import COL
from hil.cli import main
from hil.config import ConfigError, load_config
from hil.datagen.cases import landing_run, sweep_config
from hil.datagen.execute import run_sweep
from hil.datagen.sweep import load_sweep
from rom.dataset import DatasetError, load_manifest, read_landing, read_run, run_file, verify_run

REPO = Path(__file__).resolve().parents[1]


def _arrays(out: Path) -> dict:
    """run id -> {array name: array} of every done run."""
    man = load_manifest(out)
    return {rid: read_run(run_file(out, rid))["arrays"] for rid, r in man["runs"].items() if r["status"] == "done"}


def _same_data(a: dict, b: dict) -> None:
    assert sorted(a) == sorted(b)
    for rid in a:
        assert sorted(a[rid]) == sorted(b[rid]), rid
        for name, value in a[rid].items():
            if name.endswith(":columns"):
                assert value == b[rid][name]
            else:
                np.testing.assert_array_equal(value, b[rid][name], err_msg=f"{rid}/{name}")


@pytest.fixture(scope="module")
def small_local(tmp_path_factory):
    out = tmp_path_factory.mktemp("small_local")
    man = run_sweep(load_sweep("small"), load_config(), out, workers=2, progress=False, say=lambda m: None)
    return out, man


def test_small_sweep_runs_every_kind_into_valid_files(small_local):
    out, man = small_local
    sweep = load_sweep("small")
    assert {r["status"] for r in man["runs"].values()} == {"done"}
    assert {c["kind"] for c in sweep.cases} == {"landing", "nose_gear", "main_gear", "hook", "arresting_gear"}
    for rid in man["runs"]:
        run = read_run(run_file(out, rid))
        a, attrs = run["arrays"], run["attrs"]
        assert attrs["schema"] == "tailhook.dataset/1" and attrs["model_hash"] == load_config().digest()
        assert attrs["code_version"].startswith("0.1.0+src.")
        n = a["t_s"].size
        assert n >= 40 and np.all(np.diff(a["t_s"]) > 0)
        assert a["airframe/state"].shape == (n, 13) and a["energy"].shape == (n, 4)
        q = a["airframe/state"][:, 6:10]
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
        segments = attrs["segments"]  # one per model: rebuilt when the throat passes a wire
        snaps = sum(a[f"snapshots/{k}/t_s"].size for k in range(len(segments)))
        assert snaps == 6 and all(a[f"snapshots/{k}/u"].shape[0] == a[f"snapshots/{k}/t_s"].size
                                  for k in range(len(segments)))
        assert set(run["conditions"]) == set(man["runs"][rid]["conditions"])
        parts = attrs["parts"]
        if "hook" in parts:
            assert a["interface/hook/wrench"].shape == (n, 6)
            np.testing.assert_array_equal(a["interface/hook/airframe"], a["airframe/state"])  # a link, same data
        if "wire" in parts:
            np.testing.assert_array_equal(a["interface/arresting_gear/throat"], a["interface/hook/throat"])
    # The index file shows every run as a group.
    with h5py.File(out / "dataset.h5", "r") as fh:
        assert sorted(fh["runs"]) == sorted(man["runs"])
        assert "airframe" in fh["runs/landing-0000"]


def test_dask_cluster_gives_the_same_data(small_local, tmp_path):
    from dask.distributed import LocalCluster

    out = tmp_path / "dask"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        man = run_sweep(load_sweep("small"), load_config(), out, scheduler=cluster.scheduler_address,
                        progress=False, say=lambda m: None)
    assert {r["status"] for r in man["runs"].values()} == {"done"}
    _same_data(_arrays(small_local[0]), _arrays(out))


def test_a_killed_sweep_resumes_to_a_complete_dataset(small_local, tmp_path):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "hil.cli", "datagen", "small", "--out", str(out), "--workers", "1", "--json"]
    proc = subprocess.Popen(cmd, cwd=REPO, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120.0
    while len(list((out / "runs").glob("*.h5"))) < 2:
        assert proc.poll() is None, "the sweep ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the client and its worker, mid-sweep
    proc.wait()
    man = load_manifest(out)
    assert sum(r["status"] == "done" for r in man["runs"].values()) < len(man["runs"])
    again = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    summary = json.loads(again.stdout)
    assert summary["runs_done"] == summary["runs_total"] == 7
    files = sorted(p.name for p in (out / "runs").iterdir())
    assert files == sorted(f"{rid}.h5" for rid in load_manifest(out)["runs"])  # no duplicate, no leftover
    _same_data(_arrays(small_local[0]), _arrays(out))


def test_corrupt_and_truncated_runs_are_reported_and_run_again(small_local, tmp_path):
    out = tmp_path / "damaged"
    shutil.copytree(small_local[0], out)
    truncated, tampered = run_file(out, "landing-0000"), run_file(out, "hook-0000")
    data = truncated.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    with h5py.File(tampered, "r+") as fh:
        fh["hook-0000/diagnostics"][3, 0] += 1.0
    with pytest.raises(DatasetError, match="truncated or corrupt"):
        verify_run(truncated)
    with pytest.raises(DatasetError, match="checksum mismatch"):
        verify_run(tampered)
    said = []
    man = run_sweep(load_sweep("small"), load_config(), out, workers=1, progress=False, say=said.append)
    assert any("landing-0000.h5" in s and "running landing-0000 again" in s for s in said)
    assert any("hook-0000.h5" in s and "checksum mismatch" in s for s in said)
    assert {r["status"] for r in man["runs"].values()} == {"done"}
    _same_data(_arrays(small_local[0]), _arrays(out))


def _sweep_text(**changes) -> str:
    text = (REPO / "hil/datagen/sweeps/small.toml").read_text()
    for old, new in changes.items():
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.mark.parametrize("old,new,message", [
    ("mass_kg = [10000.0, 20000.0]", "mass_kg = [20000.0, 10000.0]", "'landings.ranges.mass_kg'.*lo > hi"),
    ("mass_kg = [10000.0, 20000.0]", "mass_kg = [10000.0, 2.0e6]", "mass_kg.*1e\\+06|mass_kg.*100000"),
    ("mass_kg = [10000.0, 20000.0]", "mass_kg = [10000.0, 20000.0]\nflap_deg = [0.0, 1.0]", "flap_deg.*unknown condition"),
    ('design = "lhs"\nruns = 3', 'design = "sobol"\nruns = 3', "'landings.design'.*allowed: lhs, grid, list"),
    ('design = "lhs"\nruns = 3', 'design = "lhs"', "'landings.runs'"),
    ("seed = 7", "seed = 7\ncolour = 1", "'colour': unknown key"),
    ("[components.hook]", "[components.tailplane]", "'components.tailplane': unknown component kind"),
    ("wire = [1, 4]\nweight_setting", "wire = [1.5, 4]\nweight_setting", "wire.*whole numbers"),
])
def test_a_bad_sweep_file_is_rejected_clearly(tmp_path, old, new, message):
    path = tmp_path / "bad.toml"
    path.write_text(_sweep_text(**{old: new}))
    with pytest.raises(ConfigError, match=message):
        load_sweep(str(path))


def test_the_cli_refuses_a_bad_sweep_and_a_missing_one(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(_sweep_text(**{"sink_rate_mps = [2.0, 7.0]": "sink_rate_mps = [7.0, 2.0]"}))
    assert main(["datagen", str(path), "--out", str(tmp_path / "d")]) == 2
    assert "sink_rate_mps" in capsys.readouterr().err
    assert main(["datagen", "nonesuch", "--out", str(tmp_path / "d")]) == 2
    assert "shipped sweep" in capsys.readouterr().err
    assert main(["datagen", "--info", str(tmp_path)]) == 2
    assert "no manifest.json" in capsys.readouterr().err


def test_a_wire_the_carrier_does_not_have_is_refused_before_running(tmp_path):
    path = tmp_path / "five.toml"
    path.write_text(_sweep_text(**{"wire = [1, 4]\nweight_setting": "wire = [5, 5]\nweight_setting"}))
    with pytest.raises(ConfigError, match="landing-0000: wire 5, but the arresting gear has wires 1 to 4"):
        run_sweep(load_sweep(str(path)), load_config(), tmp_path / "d", progress=False)


def test_a_dataset_of_another_sweep_is_not_mixed(small_local, tmp_path):
    out = tmp_path / "other"
    shutil.copytree(small_local[0], out)
    path = tmp_path / "other.toml"
    path.write_text(_sweep_text(**{"seed = 7": "seed = 8"}))
    with pytest.raises(ConfigError, match="another sweep"):
        run_sweep(load_sweep(str(path)), load_config(), out, progress=False)


def test_a_landing_is_read_by_its_id_and_anything_else_is_refused(small_local, tmp_path):
    out, man = small_local
    got, run = read_landing(out, "landing-0001")
    assert got == man and run["conditions"] == man["runs"]["landing-0001"]["conditions"]
    other = next(r for r, e in man["runs"].items() if e["kind"] != "landing")
    with pytest.raises(DatasetError, match=f"no landing run '{other}'; its landings: landing-0000, landing-0001, "
                                           "landing-0002"):
        read_landing(out, other)
    with pytest.raises(DatasetError, match="no manifest.json here"):
        read_landing(tmp_path, "landing-0000")


def test_a_landings_probe_sees_the_run_at_every_row_of_its_log():
    sweep = load_sweep("small")
    case = next(c for c in sweep.cases if c["kind"] == "landing")
    seen = []
    _, run = landing_run(sweep_config(load_config(), sweep.settings), case["conditions"], sweep.settings,
                         on_log=lambda r: seen.append(float(r.st.t[0])))
    log = run.run().log
    # Every row but the closing one, which is written after the last step.
    np.testing.assert_array_equal(seen, log[:-1, COL["t_s"]])


def test_info_reports_counts_coverage_and_size(small_local, capsys, tmp_path):
    out = small_local[0]
    assert main(["datagen", "--info", str(out), "--json", "--plots", str(tmp_path)]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {Path(p).name for p in info["plots"]} == {"dataset_conditions.png", "dataset_histories.png"}
    assert all(Path(p).stat().st_size > 10_000 for p in info["plots"])
    assert (info["runs_total"], info["runs_done"], info["runs_failed"]) == (7, 7, 0)
    assert info["bytes"] > 100_000 and info["suspect"] == []
    cov = info["coverage"]["landing"]["conditions"]["mass_kg"]
    assert cov["range"] == [10000.0, 20000.0] and 10000.0 <= cov["min"] <= cov["max"] <= 20000.0
    assert cov["filled_fraction"] == pytest.approx(0.3)  # 3 Latin-hypercube points in 3 different tenths


def test_training_and_heldout_sweeps_do_not_share_a_case():
    train, held = load_sweep("train"), load_sweep("heldout")
    assert train.ranges["landing"] == held.ranges["landing"] and train.seed != held.seed
    seen = {json.dumps(c["conditions"], sort_keys=True) for c in train.cases}
    assert not any(json.dumps(c["conditions"], sort_keys=True) in seen for c in held.cases)
    # A Latin hypercube: each landing condition's range split in `runs` strata, one point in each.
    n = sum(c["kind"] == "landing" for c in train.cases)
    for key in ("mass_kg", "engaging_speed_mps", "sink_rate_mps", "off_centre_m"):
        lo, hi = train.ranges["landing"][key]
        vals = np.array([c["conditions"][key] for c in train.cases if c["kind"] == "landing"])
        assert sorted(np.floor((vals - lo) / (hi - lo) * n).astype(int)) == list(range(n))


def test_a_dataset_trains_into_an_artifact_with_its_provenance(small_local, tmp_path, capsys):
    pytest.importorskip("torch")
    from rom.artifact import load_artifact

    out_dir, _ = small_local
    path = tmp_path / "rom.h5"
    assert main(["train", str(out_dir), "--out", str(path), "--epochs", "2", "--json"]) == 0
    art = load_artifact(path, kind="neural")
    prov = art.meta["provenance"]
    assert prov["model_hash"] == load_config().digest() and prov["sweep"] == "small"
    assert len(prov["dataset_hash"]) == 64 and prov["code_version"].startswith("0.1.0")
    assert set(art.components) == {"nose", "main", "arrest"}
    assert art.meta["training"]["arrest"]["sequences"] == 2 * 4  # 3 landings + 1 arresting-gear run, mirrored
    assert json.loads(capsys.readouterr().out)["artifact"] == str(path)


def test_pod_training_needs_engaged_arresting_gear_runs(small_local, tmp_path, capsys):
    """The small sweep's runs (50 ms) end before any wire is caught: `train --kind pod` says so,
    exit status 2, and writes nothing."""
    out_dir, _ = small_local
    path = tmp_path / "pod.h5"
    assert main(["train", str(out_dir), "--kind", "pod", "--out", str(path)]) == 2
    assert "no engaged arresting-gear runs" in capsys.readouterr().err and not path.exists()
