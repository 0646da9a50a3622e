"""Fuzzing the decoders of outside bytes (hil/reliability/fuzz.py): every target through the
mutation engine with no crash, a short coverage-guided atheris run, and the regression tests of
the bugs fuzzing found (an HDF5 file on which libhdf5 never returns; hostile ROM artifacts behind a
made-right checksum: arrays of the wrong shape, values that are not finite, meta of the wrong kind)."""

import json
import shutil
import time

import h5py
import numpy as np
import pytest

from hil.config import DATA_DIR, load_config
from hil.reliability.fuzz import _resign_artifact, fuzz_atheris, fuzz_mutate, targets
from hil.roms import load_rom
from rom import hdf5_probe
from rom.artifact import ArtifactError, load_artifact
from rom.dataset import DatasetError, read_run

HANGS = DATA_DIR.parents[2] / "tests" / "data" / "hdf5_hangs.h5"
BUDGET = {"rom_artifact": 25, "rom_artifact_resigned": 25, "dataset_run": 40, "model_toml": 60, "sweep_toml": 150,
          "hil_toml": 150, "campaign_toml": 300, "campaign_table": 40}


@pytest.mark.parametrize("name", list(targets()))
def test_the_mutation_engine_finds_no_crash(name, tmp_path):
    res = fuzz_mutate(targets()[name], seconds=60.0, max_inputs=BUDGET.get(name, 3000), seed=1, crash_dir=tmp_path)
    assert res["crashes"] == 0, res["first_crash"]
    assert res["inputs"] == BUDGET.get(name, 3000) and res["accepted"] >= 1  # the seeds themselves are read


def test_atheris_fuzzes_the_controls_decoder_without_a_crash(tmp_path):
    pytest.importorskip("atheris")
    res = fuzz_atheris(targets()["zenoh_controls"], seconds=30.0, crash_dir=tmp_path, max_inputs=50_000)
    assert res["exit_code"] == 0 and res["crashes"] == 0, res["first_crash"]
    assert res["inputs"] == 50_000 and res["coverage_edges"] > 10


@pytest.fixture
def short_probe(monkeypatch):
    monkeypatch.setattr(hdf5_probe.PROBE, "timeout_s", 3.0)


def test_an_hdf5_file_libhdf5_never_finishes_is_refused_in_time(short_probe, tmp_path):
    """Found by the mutation engine on dataset_run: 8 KB on which an attribute read never returns."""
    for read, error, where in ((lambda p: read_run(p, "run0"), DatasetError, "run0.h5"),
                               (load_artifact, ArtifactError, "rom.h5")):
        p = tmp_path / where
        shutil.copy(HANGS, p)
        t0 = time.monotonic()
        with pytest.raises(error, match="did not finish reading it in 3 s"):
            read(p)
        assert time.monotonic() - t0 < 10.0
    assert load_artifact(DATA_DIR / "ground_rom.h5").kind == "neural"  # a new probe for the next file


def test_an_hdf5_file_whose_names_are_not_text_is_refused(tmp_path):
    """Found by the mutation engine on dataset_run: TypeError in the checksum's walk of the names."""
    p = tmp_path / "run0.h5"
    shutil.copy(HANGS.with_name("hdf5_name_not_text.h5"), p)
    with pytest.raises(DatasetError, match="not a readable HDF5 run file"):
        read_run(p, "run0")


def _edited(tmp_path, edit):
    p = tmp_path / "edited.h5"
    shutil.copy(DATA_DIR / "ground_rom.h5", p)
    with h5py.File(p, "r+") as fh:
        edit(fh)
    _resign_artifact(p)
    return p


def _replace(fh, name, value):
    del fh[name]
    fh.create_dataset(name, data=value)


@pytest.mark.parametrize("edit, words", [
    # Found by the mutation engine on rom_artifact_resigned: IndexError in the loader.
    (lambda fh: _replace(fh, "components/arrest/w_ih", np.float64(1.0)), "w_ih has shape ()"),
    (lambda fh: _replace(fh, "components/main/w1", np.zeros((48, 30))), "w1 has shape (48, 30)"),
    (lambda fh: _replace(fh, "components/nose/b2", np.full(11, np.nan)), "b2 holds values that are not finite"),
    (lambda fh: _replace(fh, "components/nose/x_std", np.zeros(10)), "x_std holds values <= 0"),
])
def test_a_hostile_artifact_behind_a_made_right_checksum_is_refused(tmp_path, edit, words):
    with pytest.raises(ArtifactError, match=words.replace("(", r"\(").replace(")", r"\)")):
        load_rom(_edited(tmp_path, edit), load_config())


def test_an_artifact_whose_geometry_holds_a_table_for_a_number_is_refused(tmp_path):
    """Found by atheris on rom_artifact_resigned: TypeError building the runtime model."""
    def edit(fh):
        meta = json.loads(fh.attrs["meta"])
        meta["geometry"]["throat_b"] = [0.0, {}, 1.0]
        fh.attrs["meta"] = json.dumps(meta)
    with pytest.raises(ArtifactError, match="throat_b: expected 3 finite numbers"):
        load_rom(_edited(tmp_path, edit), load_config())


def test_an_artifact_whose_meta_is_of_the_wrong_kind_is_refused(tmp_path):
    """Found by the mutation engine on rom_artifact_resigned: TypeError reading the provenance."""
    def edit(fh):
        meta = json.loads(fh.attrs["meta"])
        meta["provenance"] = "x"
        meta["conditions_ranges"]["mass_kg"] = {}
        fh.attrs["meta"] = json.dumps(meta)
    with pytest.raises(ArtifactError, match="'provenance' must hold.*'conditions_ranges' must map"):
        load_rom(_edited(tmp_path, edit), load_config())
