"""robomimic's own readers load what compskill writes.

robomimic (0.3.0) pulls torch, torchvision and tensorboard, which compskill's environment does
not carry, so the readers run in an environment of their own: set ``COMPSKILL_ROBOMIMIC_PYTHON``
to a Python that imports robomimic and this test exports a set and loads it there with
``robomimic.utils.file_utils`` and ``SequenceDataset`` (low-dim cache, the ``success`` filter
key, ``next_obs`` loaded), comparing what they return with the set. Without the variable the
test is skipped (``docs/data_formats.md`` says how it was run).
"""

import json
import os
import subprocess

import numpy as np
import pytest

from compskill.data import Demonstration, DemoSet
from compskill.data.formats import export_demos

READER = os.environ.get("COMPSKILL_ROBOMIMIC_PYTHON")

_SCRIPT = r"""
import contextlib, json, sys
with contextlib.redirect_stdout(sys.stderr):  # robomimic prints banners
    import robomimic.utils.file_utils as FileUtils
    import robomimic.utils.obs_utils as ObsUtils
    from robomimic.utils.dataset import SequenceDataset
path, keys = sys.argv[1], json.loads(sys.argv[2])
with contextlib.redirect_stdout(sys.stderr):
    ObsUtils.initialize_obs_utils_with_obs_specs({"obs": {"low_dim": keys}})
    env_meta = FileUtils.get_env_metadata_from_dataset(path)
    shapes = FileUtils.get_shape_metadata_from_dataset(path, all_obs_keys=keys)
    def dataset(filter_key):
        return SequenceDataset(
            path, obs_keys=keys, dataset_keys=("actions", "rewards", "dones"), seq_length=1,
            hdf5_cache_mode="low_dim", filter_by_attribute=filter_key, load_next_obs=True,
        )
    every, good = dataset(None), dataset("success")
    items = [every[i] for i in range(len(every))]
print(json.dumps({
    "env_meta": env_meta,
    "ac_dim": shapes["ac_dim"],
    "n_demos": every.n_demos,
    "n_success": good.n_demos,
    "samples": len(every),
    "actions": [it["actions"][0].tolist() for it in items],
    "obs_b": [float(it["obs"]["b"][0][0]) for it in items],
    "next_obs_b": [float(it["next_obs"]["b"][0][0]) for it in items],
}))
"""


def _demos():
    rng = np.random.default_rng(0)
    demos = [
        Demonstration(
            times=np.arange(n) * 1e-3,
            states=rng.normal(size=(n, 3)),
            controls=rng.uniform(-1, 1, size=(n, 2)),
            transition=np.zeros(n, dtype=int),
            success=i != 1,
            score=0.5,
        )
        for i, n in enumerate((4, 3, 5))
    ]
    return DemoSet("toy", ["a", "b", "c"], ["u0", "u1"], ["t0"], demos)


@pytest.mark.skipif(not READER, reason="COMPSKILL_ROBOMIMIC_PYTHON names no robomimic environment")
def test_robomimic_reader_loads_the_export(tmp_path):
    demos = _demos()
    path = export_demos(demos, "robomimic", tmp_path / "d.hdf5")
    done = subprocess.run(
        [READER, "-c", _SCRIPT, str(path), json.dumps(demos.state_names)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["env_meta"] == {"env_name": "", "type": 2, "env_kwargs": {}}
    assert got["ac_dim"] == 2 and got["n_demos"] == 3 and got["n_success"] == 2
    assert got["samples"] == 12
    # robomimic's low-dim cache holds actions as float32
    np.testing.assert_allclose(
        got["actions"], np.concatenate([d.controls for d in demos]), rtol=1e-6
    )
    np.testing.assert_array_equal(got["obs_b"], np.concatenate([d.states[:, 1] for d in demos]))
    following = [np.r_[d.states[1:, 1], d.states[-1, 1]] for d in demos]
    np.testing.assert_array_equal(got["next_obs_b"], np.concatenate(following))
