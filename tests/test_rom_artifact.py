"""ROM artifacts: round trip, tampered or foreign files refused, bad input refused at save, and a
failed save leaving the previous file and no temporary files."""

import h5py
import numpy as np
import pytest

import rom.artifact
from rom.artifact import ARTIFACT_SCHEMA, ArtifactError, load_artifact, save_artifact

META = {"provenance": {"dataset": "runs/small", "model_hash": "abc123"}, "training": {"modes": 4},
        "validation": {"rel_error": 0.0125}, "components": {"hook": {"energy": 0.999}}}


def _components() -> dict:
    rng = np.random.default_rng(0)
    return {
        "hook": {"basis": rng.standard_normal((12, 4)), "mean": rng.standard_normal(12).astype(np.float32)},
        "cable": {"dof": np.arange(7, dtype=np.int32), "mask": np.array([True, False, True]),
                  "scale": np.float64(2.5)},
    }


@pytest.fixture
def saved(tmp_path):
    path = tmp_path / "sub" / "rom.h5"
    save_artifact(path, "pod", _components(), META)
    return path


def test_round_trip(saved):
    art = load_artifact(saved, kind="pod")
    assert art.kind == "pod" and art.meta == META and art.path == str(saved)
    expected = _components()
    assert sorted(art.components) == sorted(expected)
    for cname, arrays in expected.items():
        assert sorted(art.components[cname]) == sorted(arrays)
        for aname, value in arrays.items():
            got = art.components[cname][aname]
            assert isinstance(got, np.ndarray) and got.dtype == np.asarray(value).dtype
            np.testing.assert_array_equal(got, value)
    assert load_artifact(saved).kind == "pod"


def test_tampered_dataset_refused(saved):
    with h5py.File(saved, "r+") as fh:
        fh["components/hook/basis"][0, 0] += 1e-9
    with pytest.raises(ArtifactError, match="checksum|modified") as exc:
        load_artifact(saved)
    assert str(saved) in str(exc.value)


def test_tampered_meta_refused(saved):
    with h5py.File(saved, "r+") as fh:
        fh.attrs["meta"] = fh.attrs["meta"].replace("0.0125", "0.0012")
    with pytest.raises(ArtifactError, match="checksum|modified"):
        load_artifact(saved)


def test_wrong_schema_refused(saved):
    with h5py.File(saved, "r+") as fh:
        fh.attrs["schema"] = "tailhook.rom/0"
    with pytest.raises(ArtifactError) as exc:
        load_artifact(saved)
    assert "tailhook.rom/0" in str(exc.value) and ARTIFACT_SCHEMA in str(exc.value)


def test_wrong_requested_kind_refused(saved):
    with pytest.raises(ArtifactError, match="'pod'.*'neural'"):
        load_artifact(saved, kind="neural")


def test_unknown_kind_refused_at_save(tmp_path):
    with pytest.raises(ArtifactError, match="unknown.*pod, neural"):
        save_artifact(tmp_path / "rom.h5", "svd", _components(), META)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", [np.array([{"a": 1}, None], dtype=object), np.array(["a", "b"])])
def test_non_numeric_arrays_refused_at_save(tmp_path, value):
    with pytest.raises(ArtifactError, match="hook/bad.*no object or string"):
        save_artifact(tmp_path / "rom.h5", "neural", {"hook": {"bad": value}}, META)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("components", [{"a/b": {"x": np.zeros(2)}}, {"": {"x": np.zeros(2)}},
                                        {"hook": {"x/y": np.zeros(2)}}])
def test_bad_names_refused_at_save(tmp_path, components):
    with pytest.raises(ArtifactError, match="not allowed"):
        save_artifact(tmp_path / "rom.h5", "pod", components, META)


def test_non_hdf5_file_refused(tmp_path):
    path = tmp_path / "rom.h5"
    path.write_bytes(b"not an hdf5 file\x00" * 8)
    with pytest.raises(ArtifactError, match="not a readable HDF5"):
        load_artifact(path)


def test_missing_file_refused(tmp_path):
    with pytest.raises(ArtifactError, match="missing"):
        load_artifact(tmp_path / "absent.h5")


def test_failed_save_keeps_previous_file(saved, monkeypatch):
    before = saved.read_bytes()

    def fail(group):
        raise RuntimeError("disk full")

    monkeypatch.setattr(rom.artifact, "group_checksum", fail)  # fails after every array is written
    with pytest.raises(RuntimeError, match="disk full"):
        save_artifact(saved, "neural", {"net": {"w": np.ones((3, 3))}}, {})
    assert saved.read_bytes() == before
    assert [p.name for p in saved.parent.iterdir()] == [saved.name]
    monkeypatch.undo()
    assert load_artifact(saved, kind="pod").meta == META
