"""Tier 2: studies.net_watch resumes a row's checkpoint from a copy, steps it at the row's step or
a scaled one, and names a node with its bonds (a dry `test` row, checkpointed at 0.25 s)."""
import os
import re
import subprocess

import h5py
import numpy as np
import pytest

from studies import runner, runs as R
from studies.net_watch import fastest

ROW = ("description  preset  fluid  slope_deg  solid_fraction  barrier_type  end_time_s  checkpoint_interval_s  tag\n"
       "nw           'test'  'dry'  35.0       0.4983          'I'           0.3         0.25                   '_nw'\n")
STEPS = 40


def test_fastest_names_the_largest_value_and_its_id():
    assert fastest(np.array([1.0, 7.0, 3.0]), np.array([10, 11, 12])) == (7.0, 11)


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    pytest.importorskip("yade")
    tmp = tmp_path_factory.mktemp("net_watch")
    table = tmp / "nw.table"
    table.write_text(ROW)
    row, = runner.plan(str(table), str(tmp / "out"), study="group1_slope").rows
    assert runner.run_row(row)["status"] == "done"
    return table, row


def _watch(table, row, *args):
    out = subprocess.run([runner.PYTHON, "-m", "studies.net_watch", str(table), "--study", "group1_slope",
                          "--out", row.out_dir, "--line", str(row.line), "--until-s", "0.2601",
                          "--every-steps", str(STEPS), *args], cwd=R.REPO, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_it_steps_from_the_checkpoint_at_the_scaled_step_and_leaves_the_row_as_it_was(checkpointed, scale):
    table, row = checkpointed
    with h5py.File(row.h5, "r") as f:
        dt_s = float(f.attrs["dt_s"])
    before = os.stat(row.checkpoint).st_mtime_ns
    first = re.search(r"step (\d+) t ([\d.]+) s", _watch(table, row, "--step-scale", str(scale)))
    steps_to_checkpoint = round(0.25 / dt_s)
    assert int(first.group(1)) == pytest.approx(steps_to_checkpoint + STEPS, abs=1)
    assert float(first.group(2)) == pytest.approx(0.25 + STEPS * scale * dt_s, abs=2 * dt_s)
    assert os.stat(row.checkpoint).st_mtime_ns == before


def test_a_runaway_node_is_named_with_each_of_its_bonds(checkpointed):
    """Every node is 'faster' than 0 m/s: the first fastest one is described, one bond line for
    each bond the net has at that node (counted from the HDF5 file's bond list)."""
    table, row = checkpointed
    text = _watch(table, row, "--runaway-m-s", "0")
    node = int(re.search(r"^node (\d+):", text, re.M).group(1))
    with h5py.File(row.h5, "r") as f:
        bonds = f["snapshots/00000/bond_nodes"][:]
    assert text.count("CohFrictPhys") == int((bonds == node).sum()) > 0
