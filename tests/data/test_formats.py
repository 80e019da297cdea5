"""Demonstration sets out to Minari, LeRobotDataset v3 and robomimic and back: equal to the bit,
read by the formats' own libraries where they install, and bad input refused by field name."""

import json
import os

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from compskill.data import Demonstration, DemoSet
from compskill.data.exchange import demo_sets_equal, write_directory
from compskill.data.formats import FORMATS, export_demos, import_demos


def _demo(n=6, d=3, k=2, seed=0, **kw):
    rng = np.random.default_rng(seed)
    return Demonstration(
        times=np.arange(n) * 1e-3 + kw.get("t0", 0.0),
        states=rng.normal(size=(n, d)),
        controls=rng.normal(size=(n, k)),
        transition=np.where(np.arange(n) < n // 2, 0, 1) - (np.arange(n) == 0) * (n > 1),
        success=kw.get("success", True),
        score=kw.get("score", 0.8),
        style=kw.get("style", "calm"),
        seed=seed,
        transition_scores=kw.get("transition_scores", {"t0": 0.5}),
        extras=kw.get("extras", {"ctx": rng.normal(size=(n, 2)), "flag": np.arange(n) % 2 == 0}),
        metadata=kw.get("metadata", {"note": "x", "nested": {"a": [1, 2.5, None]}}),
    )


def _set(demos, task="toy"):
    return DemoSet(task, ["a", "b", "c"], ["u0", "u1"], ["t0", "t1"], demos)


def _toy():
    return _set(
        [
            _demo(seed=1),
            _demo(n=9, seed=2, success=False, score=0.1, style="fast", t0=0.25),
            _demo(n=1, seed=3, extras={}, transition_scores={}, metadata={}),
        ]
    )


def _out(tmp_path, fmt):
    return tmp_path / ("demos.hdf5" if fmt == "robomimic" else fmt)


def _round_trip(demos, fmt, tmp_path):
    path = export_demos(demos, fmt, _out(tmp_path, fmt))
    return path, import_demos(path, fmt)


@pytest.mark.parametrize("fmt", FORMATS)
def test_round_trip_is_exact(tmp_path, fmt):
    demos = _toy()
    _, back = _round_trip(demos, fmt, tmp_path)
    assert demo_sets_equal(demos, back) == []


@pytest.mark.parametrize("fmt", FORMATS)
def test_a_difference_is_seen(tmp_path, fmt):
    """The equality the round trips rely on sees one flipped bit and one changed label."""
    demos = _toy()
    _, back = _round_trip(demos, fmt, tmp_path)
    back.demos[1].states[2, 1] = np.nextafter(back.demos[1].states[2, 1], np.inf)
    back.demos[0].style = "other"
    diffs = demo_sets_equal(demos, back)
    assert any("demos[1].states" in d for d in diffs) and any("labels" in d for d in diffs)


_names = st.lists(st.text("abcdefgh_", min_size=1, max_size=6), min_size=1, max_size=4, unique=True)


@st.composite
def _demo_sets(draw):
    d_names, k_names, t_names = draw(_names), draw(_names), draw(_names)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    demos = []
    step = draw(st.sampled_from([1e-3, 0.05, 1 / 60]))  # one rate a set (LeRobot's fps)
    for i in range(draw(st.integers(1, 3))):
        n = draw(st.integers(2 if i == 0 else 1, 12))
        demos.append(
            Demonstration(
                times=draw(st.floats(0, 10)) + np.arange(n) * step,
                states=rng.normal(size=(n, len(d_names))) * 10.0 ** rng.integers(-8, 8),
                controls=rng.normal(size=(n, len(k_names))),
                transition=rng.integers(-1, len(t_names), n),
                success=draw(st.booleans()),
                score=draw(st.floats(0, 1)),
                style=draw(st.text(max_size=8)),
                seed=draw(st.integers(0, 2**32 - 1)),
                transition_scores={t: draw(st.floats(0, 1)) for t in t_names[:1]},
                extras={"e": rng.integers(-5, 5, (n, 2)).astype(np.int32)},
                metadata={"k": draw(st.text(max_size=5))},
            )
        )
    return DemoSet("prop", d_names, k_names, t_names, demos)


@pytest.mark.parametrize("fmt", FORMATS)
@settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(demos=_demo_sets())
def test_any_set_round_trips(tmp_path_factory, fmt, demos):
    path = export_demos(demos, fmt, _out(tmp_path_factory.mktemp(fmt), fmt))
    assert demo_sets_equal(demos, import_demos(path, fmt)) == []


def test_minari_reader_loads_the_export(tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    demos = _toy()
    path = export_demos(demos, "minari", tmp_path)
    assert path == tmp_path / "compskill" / "toy-demos-v0"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    dataset = minari.load_dataset("compskill/toy-demos-v0")
    assert dataset.total_episodes == 3 and dataset.total_steps == 6 + 9 + 1
    episode = next(iter(dataset.iterate_episodes([1])))
    np.testing.assert_array_equal(episode.actions, demos[1].controls)
    np.testing.assert_array_equal(episode.observations[:-1], demos[1].states)
    assert episode.rewards.sum() == 0.0 and bool(episode.terminations[-1])
    labels = json.loads(next(iter(dataset.storage.get_episode_metadata([1])))["compskill"])
    assert labels["style"] == "fast" and labels["success"] is False
    np.testing.assert_array_equal(
        episode.infos["compskill"]["transition"][:-1], demos[1].transition
    )


def test_minari_records_the_task_environment(tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    demos = DemoSet(
        "pendulum",
        ["cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort"],
        ["force"],
        ["t0"],
        [
            Demonstration(
                np.arange(3) * 1e-3,
                np.zeros((3, 6)),
                np.zeros((3, 1)),
                np.zeros(3, int),
                True,
                1.0,
            )
        ],
    )
    import gymnasium as gym

    before = gym.spec("compskill/PendulumSwingUp-v0").kwargs
    export_demos(demos, "minari", tmp_path)
    assert gym.spec("compskill/PendulumSwingUp-v0").kwargs == before  # the registry untouched
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    env = minari.load_dataset("compskill/pendulum-demos-v0").recover_environment()
    try:
        assert env.spec.id == "compskill/PendulumSwingUp-v0"
        assert env.unwrapped.max_episode_seconds == 20.0  # the task's env_kwargs
    finally:
        env.close()


def test_robomimic_layout(tmp_path):
    demos = _toy()
    path = export_demos(demos, "robomimic", tmp_path / "d.hdf5")
    with h5py.File(path, "r") as f:
        assert f["data"].attrs["total"] == 16
        env_args = json.loads(f["data"].attrs["env_args"])
        assert env_args["type"] == 2 and env_args["env_name"] == ""  # toy: no environment
        g = f["data/demo_1"]
        assert g.attrs["num_samples"] == 9
        assert sorted(g["obs"]) == ["a", "b", "c"]
        np.testing.assert_array_equal(g["obs/b"][:, 0], demos[1].states[:, 1])
        np.testing.assert_array_equal(g["actions"][()], demos[1].controls)
        assert g["dones"][-1] == 1 and g["dones"][:-1].sum() == 0
        assert g["rewards"][()].sum() == 0.0 and f["data/demo_0/rewards"][-1] == 1.0
        assert [n.decode() for n in f["mask/failure"][()]] == ["demo_1"]
        assert [n.decode() for n in f["mask/style_calm"][()]] == ["demo_0", "demo_2"]


def test_lerobot_layout(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    demos = _toy()
    demos.demos = demos.demos[:1]  # one rate: 1 kHz
    root = export_demos(demos, "lerobot", tmp_path / "lr")
    info = json.loads((root / "meta" / "info.json").read_text())
    assert info["codebase_version"] == "v3.0" and info["fps"] == 1000
    assert info["total_episodes"] == 1 and info["total_frames"] == 6
    assert info["features"]["observation.state"]["names"] == ["a", "b", "c"]
    table = pq.read_table(root / "data" / "chunk-000" / "file-000.parquet")
    for column in (
        "observation.state",
        "action",
        "timestamp",
        "frame_index",
        "episode_index",
        "index",
        "task_index",
    ):
        assert column in table.column_names
    np.testing.assert_array_equal(
        np.stack(table["action"].to_numpy(zero_copy_only=False)), demos[0].controls
    )


def test_lerobot_refuses_irregular_times(tmp_path):
    demo = _demo()
    demo.times = np.array([0.0, 0.001, 0.002, 0.0035, 0.004, 0.005])
    with pytest.raises(ValueError, match=r"demos\[0\]\.times"):
        export_demos(_set([demo]), "lerobot", tmp_path / "lr")
    assert not (tmp_path / "lr").exists()


def test_lerobot_refuses_two_rates(tmp_path):
    slow = _demo()
    slow.times = np.arange(6) * 0.05
    with pytest.raises(ValueError, match=r"demos\[1\]\.times.*20 Hz.*1000 Hz"):
        export_demos(_set([_demo(), slow]), "lerobot", tmp_path / "lr")


@pytest.mark.parametrize("fmt", FORMATS)
def test_existing_output_needs_force(tmp_path, fmt):
    out = export_demos(_toy(), fmt, _out(tmp_path, fmt))
    root = tmp_path if fmt == "minari" else out
    with pytest.raises(FileExistsError, match="--force"):
        export_demos(_toy(), fmt, _out(tmp_path, fmt))
    other = _set([_demo(seed=9)])
    export_demos(other, fmt, _out(tmp_path, fmt), force=True)
    assert demo_sets_equal(other, import_demos(out, fmt)) == []
    assert root.exists()


def test_write_directory_leaves_nothing_on_error(tmp_path):
    target = tmp_path / "ds"
    with pytest.raises(RuntimeError), write_directory(target) as tmp:
        (tmp / "half").write_text("x")
        raise RuntimeError("killed")
    assert os.listdir(tmp_path) == []


def test_failed_replace_keeps_the_old_dataset(tmp_path):
    out = export_demos(_toy(), "lerobot", tmp_path / "lr")
    bad = _demo()
    bad.times = np.array([0.0, 0.001, 0.002, 0.0035, 0.004, 0.005])
    with pytest.raises(ValueError):
        export_demos(_set([bad]), "lerobot", out, force=True)
    assert demo_sets_equal(_toy(), import_demos(out, "lerobot")) == []


@pytest.mark.parametrize("fmt", FORMATS)
def test_foreign_dataset_names_the_missing_labels(tmp_path, fmt):
    out = export_demos(_toy(), fmt, _out(tmp_path, fmt))
    if fmt == "robomimic":
        with h5py.File(out, "a") as f:
            del f["data"].attrs["compskill"]
        match = r"data\.compskill: missing"
    elif fmt == "minari":
        meta = out / "data" / "metadata.json"
        doc = json.loads(meta.read_text())
        del doc["compskill"]
        meta.write_text(json.dumps(doc))
        match = r"metadata\.compskill: missing"
    else:
        info = out / "meta" / "info.json"
        doc = json.loads(info.read_text())
        del doc["compskill"]
        info.write_text(json.dumps(doc))
        match = r"info\.compskill: missing"
    with pytest.raises(ValueError, match=match):
        import_demos(out, fmt)


@pytest.mark.parametrize("fmt", FORMATS)
def test_bad_label_is_named(tmp_path, fmt):
    out = export_demos(_toy(), fmt, _out(tmp_path, fmt))
    if fmt == "robomimic":
        with h5py.File(out, "a") as f:
            labels = json.loads(f["data/demo_1"].attrs["compskill"])
            labels["score"] = 3.0
            f["data/demo_1"].attrs["compskill"] = json.dumps(labels)
        match = r"demo_1.*score"
    elif fmt == "minari":
        with h5py.File(out / "data" / "main_data.hdf5", "a") as f:
            labels = json.loads(f["episode_1"].attrs["compskill"])
            labels["score"] = 3.0
            f["episode_1"].attrs["compskill"] = json.dumps(labels)
        match = r"episode_1.*score"
    else:
        pq = pytest.importorskip("pyarrow.parquet")
        path = out / "meta" / "episodes" / "chunk-000" / "file-000.parquet"
        table = pq.read_table(path)
        labels = table["compskill.labels"].to_pylist()
        doc = json.loads(labels[1])
        doc["score"] = 3.0
        labels[1] = json.dumps(doc)
        index = table.column_names.index("compskill.labels")
        pq.write_table(table.set_column(index, "compskill.labels", [labels]), path)
        match = r"episode 1.*score"
    with pytest.raises(ValueError, match=match):
        import_demos(out, fmt)


@pytest.mark.parametrize("fmt", FORMATS)
def test_not_a_dataset(tmp_path, fmt):
    path = tmp_path / "junk"
    path.mkdir()
    (path / "x").write_text("not data")
    target = path / "x" if fmt == "robomimic" else path
    with pytest.raises(ValueError, match=str(target.name)):
        import_demos(target, fmt)
    with pytest.raises(FileNotFoundError):
        import_demos(tmp_path / "missing", fmt)


def test_unknown_format():
    with pytest.raises(ValueError, match=r"format: expected one of"):
        export_demos(_toy(), "rlds", "x")
    with pytest.raises(ValueError, match=r"format: expected one of"):
        import_demos("x", "rlds")


def test_robomimic_refuses_a_slash_in_a_state_name(tmp_path):
    demos = DemoSet("toy", ["a/b", "c", "d"], ["u0", "u1"], ["t0", "t1"], [_demo()])
    with pytest.raises(ValueError, match=r"state_names\[0\]"):
        export_demos(demos, "robomimic", tmp_path / "d.hdf5")
    assert not (tmp_path / "d.hdf5").exists()
