"""``compskill data export | import | from-capture``: round trips through the command line, and
bad input (another task, missing features, wrong rates, bad labels) refused with exit 2 and the
field named, nothing written."""

import json
import re

import numpy as np
import pytest
import yaml

from compskill.cli import main
from compskill.data import Demonstration, DemoSet, load_demos
from compskill.data.exchange import demo_sets_equal
from compskill.data.formats import FORMATS

_PENDULUM_STATES = ["cart_pos", "cart_vel", "pole_cos", "pole_sin", "pole_vel", "effort"]
_PENDULUM_TRANSITIONS = ["t0", "t1", "t2", "t3", "t4", "t5"]


def _pendulum_set(n_demos=2, step=1e-3, task="pendulum"):
    rng = np.random.default_rng(3)
    demos = []
    for i in range(n_demos):
        n = 40 + 10 * i
        demos.append(
            Demonstration(
                times=np.arange(n) * step,
                states=rng.normal(size=(n, 6)),
                controls=rng.normal(size=(n, 1)),
                transition=np.where(np.arange(n) < n // 2, 1, 2),
                success=i % 2 == 0,
                score=0.7,
                style="gentle",
                seed=i,
                transition_scores={"t1": 0.9},
            )
        )
    return DemoSet(task, _PENDULUM_STATES, ["force"], _PENDULUM_TRANSITIONS, demos)


def _out(tmp_path, fmt):
    return tmp_path / ("demos.hdf5" if fmt == "robomimic" else fmt)


def _exported(tmp_path, fmt, demos=None):
    src = tmp_path / "demos.h5"
    (demos or _pendulum_set()).save(src)
    out = _out(tmp_path, fmt)
    assert main(["data", "export", str(src), "--format", fmt, "-o", str(out)]) == 0
    return out / "compskill" / "pendulum-demos-v0" if fmt == "minari" else out


def _import(dataset, fmt, out, task="pendulum", *extra):
    """``compskill data import DATASET --format FMT --task TASK -o OUT``; its exit status."""
    return main(
        ["data", "import", str(dataset), "--format", fmt, "--task", task, "-o", str(out), *extra]
    )


@pytest.mark.parametrize("fmt", FORMATS)
def test_export_then_import_gives_the_same_file(tmp_path, fmt, capsys):
    dataset = _exported(tmp_path, fmt)
    back = tmp_path / "back.h5"
    code = _import(dataset, fmt, back)
    assert code == 0, capsys.readouterr().err
    assert demo_sets_equal(_pendulum_set(), load_demos(back)) == []
    if fmt == "minari":
        assert "MINARI_DATASETS_PATH=" in capsys.readouterr().out


@pytest.mark.parametrize("fmt", FORMATS)
def test_relative_paths(tmp_path, fmt, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _pendulum_set().save("demos.h5")
    out = "demos.hdf5" if fmt == "robomimic" else "ds"
    assert main(["data", "export", "demos.h5", "--format", fmt, "-o", out]) == 0
    dataset = f"{out}/compskill/pendulum-demos-v0" if fmt == "minari" else out
    assert _import(dataset, fmt, "back.h5") == 0
    assert demo_sets_equal(_pendulum_set(), load_demos("back.h5")) == []


@pytest.mark.parametrize("fmt", FORMATS)
def test_import_of_another_task_is_refused(tmp_path, fmt, capsys):
    dataset = _exported(tmp_path, fmt)
    back = tmp_path / "back.h5"
    code = _import(dataset, fmt, back, "nunchaku")
    assert code == 2
    assert "task: the dataset holds demonstrations of 'pendulum'" in capsys.readouterr().err
    assert not back.exists()


def test_import_at_the_wrong_rate_is_refused(tmp_path, capsys):
    dataset = _exported(tmp_path, "lerobot", _pendulum_set(step=1 / 30))
    code = _import(dataset, "lerobot", tmp_path / "b.h5")
    assert code == 2
    assert "rate: the dataset declares 30 Hz; task 'pendulum' is controlled at 1000 Hz" in (
        capsys.readouterr().err
    )
    dataset = _exported(tmp_path, "robomimic", _pendulum_set(step=0.01))
    code = _import(dataset, "robomimic", tmp_path / "b.h5")
    assert code == 2 and "rate: demos[0].times step by 0.01 s" in capsys.readouterr().err
    assert not (tmp_path / "b.h5").exists()


def test_import_with_a_missing_feature_is_refused(tmp_path, capsys):
    dataset = _exported(tmp_path, "lerobot")
    info_path = dataset / "meta" / "info.json"
    info = json.loads(info_path.read_text())
    del info["features"]["action"]
    info_path.write_text(json.dumps(info))
    code = _import(dataset, "lerobot", tmp_path / "b.h5")
    assert code == 2 and "features.action: missing" in capsys.readouterr().err


def test_import_of_other_state_names_is_refused(tmp_path, capsys):
    demos = _pendulum_set()
    demos.state_names = ["x", *_PENDULUM_STATES[1:]]
    dataset = _exported(tmp_path, "robomimic", demos)
    code = _import(dataset, "robomimic", tmp_path / "b.h5")
    assert code == 2 and "state_names: expected the task's observation" in capsys.readouterr().err


@pytest.mark.parametrize("fmt", FORMATS)
def test_existing_output_is_kept_without_force(tmp_path, fmt, capsys):
    dataset = _exported(tmp_path, fmt)
    src = tmp_path / "demos.h5"
    out = _out(tmp_path, fmt)
    assert main(["data", "export", str(src), "--format", fmt, "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    back = tmp_path / "back.h5"
    back.write_text("keep me")
    args = ["data", "import", str(dataset), "--format", fmt, "--task", "pendulum", "-o", str(back)]
    assert main(args) == 2 and back.read_text() == "keep me"
    assert main([*args, "--force"]) == 0 and len(load_demos(back)) == 2


def test_export_onto_its_input_is_refused(tmp_path, capsys):
    src = tmp_path / "demos.h5"
    _pendulum_set().save(src)
    before = src.read_bytes()
    args = ["data", "export", str(src), "--format", "robomimic", "-o", str(src), "--force"]
    assert main(args) == 2 and "is the input" in capsys.readouterr().err
    assert src.read_bytes() == before


def test_export_of_a_bad_file_names_it(tmp_path, capsys):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    assert main(["data", "export", str(bad), "--format", "minari", "-o", str(tmp_path / "m")]) == 2
    assert "bad.h5: not an HDF5 file" in capsys.readouterr().err
    assert not (tmp_path / "m").exists()


def test_data_without_a_subcommand_prints_help(capsys):
    assert main(["data"]) == 2
    assert "export" in capsys.readouterr().err


# -- from-capture ---------------------------------------------------------------------------


def _write_capture(path, rate=60.0, seconds=1.0, delay=1 / 60, seed=0):
    """A cart moving as 0.2 sin(2 pi 0.5 t) and a pole turning at 1 rad/s, sampled at ``rate``
    and arriving ``delay`` late, with a pushing force channel."""
    rng = np.random.default_rng(seed)
    motion_t = np.arange(0.0, seconds, 1.0 / rate)
    cart = 0.2 * np.sin(np.pi * motion_t) + rng.normal(0, 1e-4, motion_t.size)
    angle = np.pi - 1.0 * motion_t
    force = 3.0 * np.cos(np.pi * motion_t)
    rows = ["t,cart_x,pole_angle,force"]
    rows += [
        f"{t + delay:.9f},{c:.9f},{a:.9f},{f:.9f}"
        for t, c, a, f in zip(motion_t, cart, angle, force, strict=True)
    ]
    path.write_text("\n".join(rows) + "\n")
    return path


_MAPPING = {
    "states": {
        "cart_pos": "cart_x",
        "cart_vel": "d(cart_x)",
        "pole_cos": "cos(pole_angle)",
        "pole_sin": "sin(pole_angle)",
        "pole_vel": "d(pole_angle)",
        "effort": "force",
    },
    "controls": {"force": "force"},
    "meas_std": {"cart_x": 1e-3},
}


def _labels(tmp_path, **changes):
    doc = json.loads(json.dumps(_MAPPING))
    doc["demos"] = {
        "a.csv": {
            "success": True,
            "score": 0.9,
            "style": "gentle",
            "seed": 5,
            "transitions": [["t1", 0.0], ["t2", 0.5], [None, 0.9]],
        },
        "b.csv": {"success": False, "score": 0.2, "transitions": [["t1", 0.0]]},
    }
    for key, value in changes.items():
        doc[key] = value
    path = tmp_path / "labels.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _from_capture(tmp_path, labels=None, rate_in="60", extra=()):
    a = _write_capture(tmp_path / "a.csv")
    b = _write_capture(tmp_path / "b.csv", seed=1)
    labels = labels or _labels(tmp_path)
    out = tmp_path / "capture.h5"
    code = main(
        [
            "data",
            "from-capture",
            str(a),
            str(b),
            "--rate-in",
            rate_in,
            "--delay",
            str(1 / 60),
            "--labels",
            str(labels),
            "--task",
            "pendulum",
            "-o",
            str(out),
            *extra,
        ]
    )
    return code, out


def test_from_capture_builds_the_task_demonstrations(tmp_path, capsys):
    code, out = _from_capture(tmp_path)
    assert code == 0, capsys.readouterr().err
    demos = load_demos(out)
    assert demos.task == "pendulum" and demos.state_names == _PENDULUM_STATES
    assert demos.control_names == ["force"] and demos.transition_names == _PENDULUM_TRANSITIONS
    a, b = demos
    assert (a.success, a.score, a.style, a.seed, b.success, b.style) == (
        True,
        0.9,
        "gentle",
        5,
        False,
        "",
    )
    np.testing.assert_allclose(np.diff(a.times), 1e-3)  # the task's 1 kHz
    assert a.times[0] == 0.0
    motion = a.times + a.metadata["t0"]  # on the capture's clock
    np.testing.assert_allclose(a.states[:, 0], 0.2 * np.sin(np.pi * motion), atol=5e-3)
    np.testing.assert_allclose(
        a.states[100:-100, 1], 0.2 * np.pi * np.cos(np.pi * motion[100:-100]), atol=0.03
    )
    np.testing.assert_allclose(a.states[:, 2], np.cos(np.pi - motion), atol=5e-3)
    np.testing.assert_allclose(a.states[100:-100, 4], -1.0, atol=0.02)
    np.testing.assert_allclose(a.controls[:, 0], a.states[:, 5])
    names = np.array(["-", *_PENDULUM_TRANSITIONS])[a.transition + 1]
    assert set(names[motion < 0.5 - 1e-6]) == {"t1"}
    assert set(names[(motion >= 0.5) & (motion < 0.9 - 1e-6)]) == {"t2"}
    assert set(names[motion >= 0.9]) == {"-"}
    assert set(b.transition.tolist()) == {1}


def test_from_capture_crops_to_start_and_end(tmp_path, capsys):
    doc = _labels(tmp_path)
    labels = yaml.safe_load(doc.read_text())
    labels["demos"]["a.csv"].update(start=0.2, end=0.8)
    doc.write_text(yaml.safe_dump(labels))
    code, out = _from_capture(tmp_path, labels=doc)
    assert code == 0, capsys.readouterr().err
    a, b = load_demos(out)
    motion = a.times + a.metadata["t0"]
    assert a.times[0] == 0.0 and 0.2 <= motion[0] < 0.2 + 1e-3 and motion[-1] <= 0.8 + 1e-9
    assert b.metadata["t0"] < 0.05  # uncropped: from the first sample's measurement (t = 0)


def test_from_capture_smoothed_rows_start_at_the_first_measurement(tmp_path):
    """Smoothed rows start when the first sample was measured (t = 0), causal ones when it
    arrived (1/60 s later), as the robot would have had it."""
    for folder, extra, t0 in (("smoothed", [], 0.0), ("causal", ["--causal"], 1 / 60)):
        (tmp_path / folder).mkdir()
        code, out = _from_capture(tmp_path / folder, extra=extra)
        assert code == 0
        assert load_demos(out)[0].metadata["t0"] == pytest.approx(t0, abs=1e-6)


def test_from_capture_causal_is_the_live_estimate(tmp_path):
    code, out = _from_capture(tmp_path, extra=["--causal"])
    assert code == 0
    assert load_demos(out)[0].metadata["smooth"] is False


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"states": {k: v for k, v in _MAPPING["states"].items() if k != "effort"}},
            r"states: expected exactly the task's .*missing \['effort'\]",
        ),
        (
            {"states": {**_MAPPING["states"], "effort": "torque"}},
            r"states.effort: no channel 'torque' in the capture",
        ),
        (
            {"states": {**_MAPPING["states"], "effort": "exp(force)"}},
            r"states.effort: expected a channel, d\(channel\)",
        ),
        ({"controls": {"push": "force"}}, r"controls: expected exactly the task's \['force'\]"),
        (
            {"demos": {"a.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]}}},
            r"demos: no labels for \['b.csv'\]",
        ),
        (
            {
                "demos": {
                    "a.csv": {"success": "yes", "score": 0.9, "transitions": [["t1", 0.0]]},
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv.success: expected true or false",
        ),
        (
            {
                "demos": {
                    "a.csv": {"success": True, "score": 1.5, "transitions": [["t1", 0.0]]},
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv: score",
        ),
        (
            {
                "demos": {
                    "a.csv": {"success": True, "score": 0.5, "transitions": [["t9", 0.0]]},
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv.transitions\[0\]: no transition 't9'",
        ),
        (
            {
                "demos": {
                    "a.csv": {
                        "success": True,
                        "score": 0.5,
                        "transitions": [["t1", 0.5], ["t2", 0.1]],
                    },
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv.transitions: start times must increase",
        ),
        (
            {
                "demos": {
                    "a.csv": {
                        "success": True,
                        "score": 0.5,
                        "start": 0.5,
                        "end": 0.5,
                        "transitions": [["t1", 0.0]],
                    },
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv.end: must be after start",
        ),
        (
            {
                "demos": {
                    "a.csv": {
                        "success": True,
                        "score": 0.5,
                        "start": 5.0,
                        "transitions": [["t1", 0.0]],
                    },
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv: no estimate between start and end",
        ),
        (
            {
                "demos": {
                    "a.csv": {
                        "success": True,
                        "score": 0.5,
                        "start": "soon",
                        "transitions": [["t1", 0.0]],
                    },
                    "b.csv": {"success": True, "score": 0.9, "transitions": [["t1", 0.0]]},
                }
            },
            r"demos.a.csv.start: expected a time in seconds",
        ),
        ({"meas_std": {"cart_x": -1}}, r"meas_std: expected a mapping of channel to a number > 0"),
        ({"meas_std": {"wheel": 0.1}}, r"meas_std: no channels \['wheel'\]"),
        ({"extra": 1}, r"unknown keys \['extra'\]"),
    ],
)
def test_from_capture_bad_labels_are_named(tmp_path, capsys, change, message):
    code, out = _from_capture(tmp_path, labels=_labels(tmp_path, **change))
    assert code == 2
    assert re.search(message, capsys.readouterr().err), message
    assert not out.exists()


def test_from_capture_wrong_rate_is_named(tmp_path, capsys):
    code, out = _from_capture(tmp_path, rate_in="30")
    assert code == 2 and "rate_in" in capsys.readouterr().err
    assert not out.exists()


def test_from_capture_of_a_missing_file(tmp_path, capsys):
    code = main(
        [
            "data",
            "from-capture",
            str(tmp_path / "none.csv"),
            "--rate-in",
            "60",
            "--delay",
            "0",
            "--labels",
            str(_labels(tmp_path)),
            "--task",
            "pendulum",
            "-o",
            str(tmp_path / "o.h5"),
        ]
    )
    assert code == 2 and "none.csv" in capsys.readouterr().err


def test_minari_dataset_id(tmp_path, capsys):
    src = tmp_path / "demos.h5"
    _pendulum_set().save(src)
    args = ["data", "export", str(src), "--format", "minari", "-o", str(tmp_path / "root")]
    assert main([*args, "--dataset-id", "lab/swing-demos-v3"]) == 0
    assert "minari.load_dataset('lab/swing-demos-v3')" in capsys.readouterr().out
    assert _import(tmp_path / "root" / "lab" / "swing-demos-v3", "minari", tmp_path / "b.h5") == 0
    assert main([*args, "--dataset-id", "not an id!"]) == 2
    assert "dataset_id: Malformed dataset ID" in capsys.readouterr().err
    lerobot = ["data", "export", str(src), "--format", "lerobot", "-o", str(tmp_path / "lr")]
    assert main([*lerobot, "--dataset-id", "x-v0"]) == 2
    assert "dataset_id: only the minari format takes one" in capsys.readouterr().err
