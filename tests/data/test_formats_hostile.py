"""Hostile datasets given to ``compskill data import``: refused with exit 2, the file and the
field named, no traceback, nothing written; the formats' readers are not handed a file that
declares more than compskill reads."""

import json

import h5py
import numpy as np
import pytest

from compskill.cli import main
from compskill.data import Demonstration, DemoSet
from compskill.data.formats import export_demos


def _set():
    demos = [
        Demonstration(
            np.arange(5) * 1e-3, np.ones((5, 2)), np.zeros((5, 1)), np.zeros(5, int), True, 0.5
        )
    ]
    return DemoSet("toy", ["a", "b"], ["u"], ["t0"], demos)


def _import(path, fmt, tmp_path, capsys):
    out = tmp_path / "back.h5"
    code = main(
        ["data", "import", str(path), "--format", fmt, "--task", "pendulum", "-o", str(out)]
    )
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert not out.exists()
    return err


def _minari(tmp_path):
    return export_demos(_set(), "minari", tmp_path / "m")


def test_minari_declared_huge_is_refused_before_minari_reads_it(tmp_path, capsys):
    path = _minari(tmp_path)
    with h5py.File(path / "data" / "main_data.hdf5", "a") as f:
        del f["episode_0/actions"]
        f["episode_0"].create_dataset("actions", shape=(10**9, 1), dtype="f8")  # never written
    err = _import(path, "minari", tmp_path, capsys)
    assert "main_data.hdf5:/episode_0/actions: declares 8,000,000,000 bytes" in err


def test_minari_external_link_is_refused(tmp_path, capsys):
    path = _minari(tmp_path)
    with h5py.File(path / "data" / "main_data.hdf5", "a") as f:
        del f["episode_0/actions"]
        f["episode_0/actions"] = h5py.ExternalLink("/etc/passwd", "/x")
    err = _import(path, "minari", tmp_path, capsys)
    assert "main_data.hdf5:/episode_0/actions: a link to '/etc/passwd'" in err


def test_minari_group_cycle_is_refused(tmp_path, capsys):
    path = _minari(tmp_path)
    with h5py.File(path / "data" / "main_data.hdf5", "a") as f:
        f["episode_0"]["back"] = f["episode_0"]  # a hard link to its own group
    assert "main_data.hdf5:/episode_0/back: links to a group already" in _import(
        path, "minari", tmp_path, capsys
    )


@pytest.mark.parametrize("text", ["{not json", "[1, 2]"])
def test_minari_bad_metadata(tmp_path, capsys, text):
    path = _minari(tmp_path)
    (path / "data" / "metadata.json").write_text(text)
    err = _import(path, "minari", tmp_path, capsys)
    assert str(path) in err


def test_minari_other_storage_is_named(tmp_path, capsys):
    path = _minari(tmp_path)
    meta = path / "data" / "metadata.json"
    doc = json.loads(meta.read_text())
    doc["data_format"] = "arrow"
    meta.write_text(json.dumps(doc))
    assert "metadata.data_format: compskill reads Minari's hdf5 storage" in _import(
        path, "minari", tmp_path, capsys
    )


def test_robomimic_external_link_is_refused(tmp_path, capsys):
    path = export_demos(_set(), "robomimic", tmp_path / "r.hdf5")
    with h5py.File(path, "a") as f:
        del f["data/demo_0/actions"]
        f["data/demo_0/actions"] = h5py.ExternalLink("/etc/passwd", "/x")
    assert "data.demo_0.actions: a link to '/etc/passwd'" in _import(
        path, "robomimic", tmp_path, capsys
    )


def test_robomimic_declared_huge_is_refused(tmp_path, capsys):
    path = export_demos(_set(), "robomimic", tmp_path / "r.hdf5")
    with h5py.File(path, "a") as f:
        del f["data/demo_0/obs/a"]
        f["data/demo_0/obs"].create_dataset("a", shape=(10**9, 1), dtype="f8")
    assert "data.demo_0.obs.a: declares 8,000,000,000 bytes" in _import(
        path, "robomimic", tmp_path, capsys
    )


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda info: info.update(codebase_version="v2.1"), "info.codebase_version: expected v3.x"),
        (lambda info: info.update(fps=0), "info.fps: expected a whole number >= 1"),
        (lambda info: info.update(fps=29.97), "info.fps: expected a whole number >= 1"),
        (
            lambda info: info["features"].pop("observation.state"),
            "features.observation.state: missing",
        ),
        (
            lambda info: info["features"]["observation.state"].update(names=["x", "y"]),
            "features.observation.state.names",
        ),
        (
            lambda info: info["features"].update(
                {"compskill.extras.ghost": {"dtype": "float64", "shape": [1], "names": None}}
            ),
            "data: no column 'compskill.extras.ghost'",
        ),
    ],
)
def test_lerobot_bad_info_is_named(tmp_path, capsys, edit, message):
    root = export_demos(_set(), "lerobot", tmp_path / "lr")
    path = root / "meta" / "info.json"
    info = json.loads(path.read_text())
    edit(info)
    path.write_text(json.dumps(info))
    assert message in _import(root, "lerobot", tmp_path, capsys)


def test_lerobot_info_not_json(tmp_path, capsys):
    root = export_demos(_set(), "lerobot", tmp_path / "lr")
    (root / "meta" / "info.json").write_bytes(b"\xff\xfe{")
    assert "meta/info.json: not JSON" in _import(root, "lerobot", tmp_path, capsys)


def test_lerobot_corrupt_parquet_is_named(tmp_path, capsys):
    root = export_demos(_set(), "lerobot", tmp_path / "lr")
    (root / "data" / "chunk-000" / "file-000.parquet").write_bytes(b"PAR1 not really")
    assert str(root) in _import(root, "lerobot", tmp_path, capsys)


def test_lerobot_wrong_width_is_named(tmp_path, capsys):
    root = export_demos(_set(), "lerobot", tmp_path / "lr")
    path = root / "meta" / "info.json"
    info = json.loads(path.read_text())
    info["features"]["observation.state"]["shape"] = [3]
    path.write_text(json.dumps(info))
    assert "data.observation.state: expected 3 values a frame" in _import(
        root, "lerobot", tmp_path, capsys
    )
