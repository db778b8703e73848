"""Tier 2: a dry run stopped after a checkpoint and resumed continues the same HDF5 series
with no gap and no duplicate: the same report times as an uninterrupted run, the same
values up to the checkpoint, and the same state at it. The resumed run is not bit-identical
afterwards: YADE's collider rebuilds its sorted lists after O.load and may order new
contacts differently, so the sums of contact forces round differently, and a granular flow
amplifies that (about x10 per 5 ms here); so the check after the checkpoint is that the
first 10 ms agree to 1e-9, i.e. the run resumed from the saved state and not another."""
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
            before = t_a <= 0.4 + 1e-9
            for name in a["series"][group]:
                np.testing.assert_array_equal(b["series"][group][name][before], a["series"][group][name][before],
                                              err_msg=f"{group}/{name}")
        assert sorted(a["snapshots"]) == sorted(b["snapshots"])
        t = a["series/debris/time_s"][:, 0]
        soon = (t > 0.4) & (t < 0.41)
        for name in ("mean_velocity_x_m_s", "kinetic_energy_J", "max_speed_m_s"):
            np.testing.assert_allclose(b[f"series/debris/{name}"][soon], a[f"series/debris/{name}"][soon],
                                       rtol=1e-9, err_msg=name)
