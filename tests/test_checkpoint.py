"""Tier 2: a dry run stopped after a checkpoint and resumed continues the same HDF5 series
with no gap and no duplicate, and is the uninterrupted run to the bit (same thread count):
every checkpoint is reloaded in place at once (``sim.checkpoint.reload``), so the resumed
run continues from the very state the uninterrupted one continued from."""
import dataclasses

import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

from sim import debris_impact
from sim.build import build
from sim.checkpoint import paths, resume
from sim.run import run

CHECKPOINT_S = 0.2


def scene_in(out_dir):
    out_dir.mkdir()
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(out_dir), "end_time_s": 0.7}
    scene = debris_impact.scene_from_params(params)
    return dataclasses.replace(scene, run=dataclasses.replace(scene.run, checkpoint_interval_s=CHECKPOINT_S))


def test_resumed_run_continues_the_series_without_gap_or_duplicate(tmp_path):
    whole = scene_in(tmp_path / "whole")
    run(build(whole), progress=False)
    parts = scene_in(tmp_path / "parts")
    run(build(parts), end_time_s=0.5, progress=False)   # checkpoints at 0.2 and 0.4, dies at 0.5
    assert all(p.exists() for p in map(__import__("pathlib").Path, paths(parts)))
    run(resume(parts), progress=False)
    with h5py.File(whole.outputs.h5_path) as a, h5py.File(parts.outputs.h5_path) as b:
        for group in a["series"]:
            t_a, t_b = a["series"][group]["time_s"][:, 0], b["series"][group]["time_s"][:, 0]
            np.testing.assert_array_equal(t_b, t_a, err_msg=group)
            for name in a["series"][group]:
                if not name.startswith(("wall_", "cpu_")):     # the clocks differ
                    np.testing.assert_array_equal(b["series"][group][name][()], a["series"][group][name][()],
                                                  err_msg=f"{group}/{name}")
        assert sorted(a["snapshots"]) == sorted(b["snapshots"])
        for snap in a["snapshots"]:
            for name in a["snapshots"][snap]:
                np.testing.assert_array_equal(b["snapshots"][snap][name][()], a["snapshots"][snap][name][()])
