"""LeRobot's own reader loads what compskill writes.

LeRobot's dataset class is a torch ``Dataset`` and its package pins versions that compskill's
environment does not share (numpy, torch, torchvision), so the reader runs in an environment of
its own: set ``COMPSKILL_LEROBOT_PYTHON`` to a Python that imports LeRobotDataset (the package
``lerobot``, or the standalone ``lerobot-dataset``) and this test exports a set, loads it there
from a local root with the hub offline, and compares what the reader returns. Without the
variable the test is skipped (``docs/data_formats.md`` says how it was run).
"""

import json
import os
import subprocess

import numpy as np
import pytest

from compskill.data import Demonstration, DemoSet
from compskill.data.formats import export_demos

READER = os.environ.get("COMPSKILL_LEROBOT_PYTHON")

_SCRIPT = r"""
import json, sys
try:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
except ImportError:
    from ledataset.datasets.lerobot_dataset import LeRobotDataset
root = sys.argv[1]
ds = LeRobotDataset("local/compskill", root=root)
table = ds.hf_dataset.data  # the arrow table: the stored dtypes
out = {
    "fps": ds.fps,
    "num_episodes": ds.num_episodes,
    "num_frames": len(ds),
    "features": sorted(ds.features),
    "tasks": [ds[i]["task"] for i in (0, len(ds) - 1)],
    "state_row_5": ds[5]["observation.state"].tolist(),
    "state_type": str(table.schema.field("observation.state").type),
    "states": [list(map(float, r)) for r in table.column("observation.state").to_pylist()],
    "episode_lengths": [int(n) for n in ds.meta.episodes["length"]],
    "transition": table.column("compskill.transition").to_pylist(),
}
wide = LeRobotDataset(
    "local/compskill", root=root, delta_timestamps={"action": [0.0, 1.0 / ds.fps]}
)
out["delta_action_shape"] = list(wide[0]["action"].shape)
print(json.dumps(out))
"""


def _demos(step):
    rng = np.random.default_rng(0)
    demos = [
        Demonstration(
            times=np.arange(n) * step,
            states=rng.normal(size=(n, 3)),
            controls=rng.normal(size=(n, 1)),
            transition=np.where(np.arange(n) < n // 2, 0, 1),
            success=i == 0,
            score=0.5,
            style="calm",
        )
        for i, n in enumerate((7, 5))
    ]
    return DemoSet("toy", ["a", "b", "c"], ["u"], ["t0", "t1"], demos)


@pytest.mark.skipif(not READER, reason="COMPSKILL_LEROBOT_PYTHON names no LeRobot environment")
@pytest.mark.parametrize(("step", "fps"), [(1e-3, 1000), (0.05, 20)])
def test_lerobot_reader_loads_the_export(tmp_path, step, fps):
    demos = _demos(step)
    root = export_demos(demos, "lerobot", tmp_path / "ds")
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}
    done = subprocess.run(
        [READER, "-c", _SCRIPT, str(root)], capture_output=True, text=True, env=env, timeout=300
    )
    assert done.returncode == 0, done.stderr[-3000:]
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["fps"] == fps and got["num_episodes"] == 2 and got["num_frames"] == 12
    assert got["episode_lengths"] == [7, 5] and got["tasks"] == ["toy", "toy"]
    assert {"observation.state", "action", "compskill.time", "compskill.transition"} <= set(
        got["features"]
    )
    assert got["state_type"].startswith("fixed_size_list<") and "double" in got["state_type"]
    stacked = np.concatenate([d.states for d in demos])
    np.testing.assert_array_equal(np.array(got["states"]), stacked)  # float64, to the bit
    np.testing.assert_allclose(got["state_row_5"], stacked[5], rtol=1e-6)  # torch's float32
    assert got["transition"] == np.concatenate([d.transition for d in demos]).tolist()
    assert got["delta_action_shape"] == [2]
