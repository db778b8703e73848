"""Tier 2: faults lose nothing (issue "faults"): the scene script killed by SIGTERM or SIGKILL
mid-run, resumed from its checkpoint; a disk that fills up.

The script runs as users run it: ``yade -n -x yade_scripts/debris_impact.py`` on a one-row
table (``YADE_BATCH``, as ``yade-batch`` sets it), the dry ``test`` preset."""
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

pytestmark = pytest.mark.xdist_group("test_faults")   # module fixtures: one worker runs the file

pytest.importorskip("yade")

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(REPO, "yade_scripts", "debris_impact.py")
REPORT_S = 0.005
BASE_ROW = dict(preset="'test'", end_time_s="0.8", report_interval_s=str(REPORT_S),
                flush_interval_wall_s="0.3", snapshot_interval_s="0.0")


def start(folder, log_dir=None, **row):
    """The scene script on a one-row table in ``folder``, its output in ``log_dir/run.log``
    (default ``folder``); returns the process."""
    cells = {**BASE_ROW, **{k: repr(v) if isinstance(v, str) else str(v) for k, v in row.items()}}
    table = os.path.join(folder, "row.table")
    with open(table, "w") as f:
        f.write("description " + " ".join(cells) + "\n")
        f.write("run " + " ".join(cells.values()) + "\n")
    env = dict(os.environ, YADE_BATCH=f"{table}:2", OMP_NUM_THREADS="1")
    log = open(os.path.join(log_dir or folder, "run.log"), "ab")
    return subprocess.Popen(["yade", "-n", "-x", SCRIPT], cwd=folder, env=env,
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def h5_of(folder):
    names = [n for n in os.listdir(folder) if n.endswith(".h5")]
    assert len(names) == 1, names
    return os.path.join(folder, names[0])


def last_report_s(path):
    """The last flushed report time, or -1 while the file is not yet readable (a read that
    meets a flush half-written sees a torn file: h5py raises OSError or RuntimeError)."""
    try:
        with h5py.File(path, "r", locking=False) as f:
            return float(f["series/debris/time_s"][-1, 0]) if "series/debris/time_s" in f else -1.0
    except (OSError, RuntimeError, KeyError, IndexError):
        return -1.0


def wait_for_report(folder, t_s, timeout_s=240):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        names = [n for n in os.listdir(folder) if n.endswith(".h5")]
        if names and last_report_s(os.path.join(folder, names[0])) >= t_s:
            return last_report_s(os.path.join(folder, names[0]))
        time.sleep(0.05)
    raise AssertionError(f"no report at t >= {t_s} s within {timeout_s} s")


def series(path):
    with h5py.File(path, "r", locking=False) as f:
        out = {f"{g}/{n}": f["series"][g][n][()] for g in f["series"] for n in f["series"][g]}
        out["initial_mass_kg"] = f["series/debris"].attrs["initial_mass_kg"]
        return out


def assert_intact(s):
    """Every series finite, each group's series equally long, report times on the schedule
    with no gap and no duplicate (the end-of-run report may come early, at the end time)."""
    for name, values in s.items():
        assert np.all(np.isfinite(values)), name
    groups = {k.split("/")[0] for k in s if "/" in k}
    for g in groups:
        lengths = {len(v) for k, v in s.items() if k.startswith(g + "/")}
        assert len(lengths) == 1, (g, lengths)
    dt = np.diff(s["debris/time_s"][:, 0])
    assert np.allclose(dt[:-1], REPORT_S, rtol=0.05) and 0 < dt[-1] <= REPORT_S * 1.05, \
        "gap or duplicate in the report times"


CHECKPOINT_S = 0.1


def assert_same_run(a, b, n=None):
    """Series equal to the bit (the first ``n`` reports, or all); the clocks' series excepted."""
    for name, values in a.items():
        if "/" in name and not name.split("/")[1].startswith(("wall_", "cpu_")):
            np.testing.assert_array_equal(values[:n], b[name][:n], err_msg=name)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("uninterrupted"))
    assert start(folder, checkpoint_interval_s=CHECKPOINT_S).wait(timeout=600) == 0
    return series(h5_of(folder))


def test_sigterm_stops_with_a_readable_file_and_the_resumed_run_is_the_same_run(tmp_path, uninterrupted):
    """SIGTERM: the run stops between two steps within POLL_STEPS, flushes its file and keeps
    its last periodic checkpoint; resumed from it, the run ends as the uninterrupted run, to
    the bit (one thread both times), with no gap or duplicate in the series."""
    folder = str(tmp_path)
    proc = start(folder, checkpoint_interval_s=CHECKPOINT_S)
    wait_for_report(folder, 0.35)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) != 0
    log = open(os.path.join(folder, "run.log")).read()
    assert "SIGTERM at t =" in log and "last periodic checkpoint" in log
    path = h5_of(folder)
    stopped = series(path)
    assert_intact(stopped)
    assert 0.35 <= stopped["debris/time_s"][-1, 0] < 0.8
    assert_same_run(stopped, uninterrupted, len(stopped["debris/time_s"]))
    assert start(folder, checkpoint_interval_s=CHECKPOINT_S, resume=True).wait(timeout=600) == 0
    assert "resumed from" in open(os.path.join(folder, "run.log")).read()
    resumed = series(path)
    assert_intact(resumed)
    assert len(resumed["debris/time_s"]) == len(uninterrupted["debris/time_s"])
    assert_same_run(resumed, uninterrupted)


@pytest.mark.parametrize("kill_after_s", [0.25, 0.45])
def test_sigkill_leaves_a_readable_file_and_the_resumed_run_is_the_same_run(tmp_path, uninterrupted, kill_after_s):
    """SIGKILL: nothing runs at the kill, yet the file opens with every report flushed before
    it (the file is closed between writes); resumed from the last periodic checkpoint, the
    run ends as the uninterrupted run, to the bit."""
    folder = str(tmp_path)
    proc = start(folder, checkpoint_interval_s=CHECKPOINT_S)
    seen = wait_for_report(folder, kill_after_s)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    path = h5_of(folder)
    killed = series(path)
    assert_intact(killed)
    assert killed["debris/time_s"][-1, 0] >= seen     # a flushed report is never lost
    assert start(folder, checkpoint_interval_s=CHECKPOINT_S, resume=True).wait(timeout=600) == 0
    resumed = series(path)
    assert_intact(resumed)
    assert_same_run(resumed, uninterrupted)


def test_coupled_run_resumes_from_the_solver_fields_saved_with_its_checkpoint(tmp_path):
    """A coupled run (test preset, water and air) stopped by SIGTERM stops where an exchange
    is due, has the solver write its fields there and checkpoints; the resumed run restarts
    the solver from those fields. The DEM is not reloaded in place here, so the resumed run
    is a close twin, not the same bits: the first 10 ms after the checkpoint agree to 1e-9
    (grain kinetic energy, water volumes up- and downstream; a solver restarted from other
    fields would differ at once, at O(1)), the final water volume agrees with the uninterrupted
    run's to 1e-6, the grains' mass is accounted to 1e-12, and the series has no gap or duplicate."""
    whole, parts = str(tmp_path / "whole"), str(tmp_path / "parts")
    os.makedirs(whole)
    os.makedirs(parts)
    row = dict(fluid="mixture", end_time_s=0.6)
    assert start(whole, **row).wait(timeout=600) == 0
    proc = start(parts, **row)
    wait_for_report(parts, 0.25)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) != 0
    log = open(os.path.join(parts, "run.log")).read()
    assert "SIGTERM at t =" in log and "checkpoint and" in log
    t_ckpt = series(h5_of(parts))["debris/time_s"][-1, 0]
    assert start(parts, resume=True, **row).wait(timeout=600) == 0
    a, b = series(h5_of(whole)), series(h5_of(parts))
    assert_intact(b)
    t = a["debris/time_s"][:, 0]
    np.testing.assert_array_equal(b["debris/time_s"][:, 0], t)
    n = int(np.count_nonzero(t <= t_ckpt))
    assert_same_run(b, a, n)
    soon = (t > t_ckpt) & (t < t_ckpt + 0.01)
    water = lambda s: s["fluid/water_upstream_m3"][-1, 0] + s["fluid/water_downstream_m3"][-1, 0]  # noqa: E731
    np.testing.assert_allclose(b["debris/kinetic_energy_J"][soon], a["debris/kinetic_energy_J"][soon], rtol=1e-9)
    for name in ("fluid/water_upstream_m3", "fluid/water_downstream_m3"):   # 1e-9 of all the water
        np.testing.assert_allclose(b[name][soon], a[name][soon], rtol=0, atol=1e-9 * water(a), err_msg=name)
    assert water(b) == pytest.approx(water(a), rel=1e-6)
    mass = lambda s: (s["debris/retained_mass_kg"] + s["debris/passed_mass_kg"] + s["debris/in_flight_mass_kg"])[-1, 0]  # noqa: E731
    assert mass(b) == pytest.approx(b["initial_mass_kg"], rel=1e-12)


def _mount_tmpfs(folder, size):
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    os.makedirs(folder, exist_ok=True)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", folder]).returncode != 0:
        pytest.skip("cannot mount a tmpfs here")


def test_a_disk_too_small_is_refused_before_the_run(tmp_path):
    folder = str(tmp_path / "small")
    _mount_tmpfs(folder, "64k")
    try:
        proc = start(folder, log_dir=str(tmp_path))
        assert proc.wait(timeout=120) != 0
        log = open(os.path.join(str(tmp_path), "run.log")).read()
        assert "MB free in" in log and "outputs.h5_path" in log
    finally:
        subprocess.run(["umount", "-l", folder])


def test_a_disk_that_fills_up_mid_run_stops_it_with_the_write_error(tmp_path):
    folder = str(tmp_path / "filling")
    _mount_tmpfs(folder, "8m")
    try:
        proc = start(folder, log_dir=str(tmp_path))
        wait_for_report(folder, 0.1)
        with open(os.path.join(folder, "filler"), "wb", buffering=0) as f:    # every free byte
            try:
                while True:
                    f.write(b"\0" * 4096)
            except OSError:
                pass
        assert proc.wait(timeout=120) != 0
        log = open(os.path.join(str(tmp_path), "run.log")).read()
        assert "No space left on device" in log and "buffered report values failed" in log
    finally:
        subprocess.run(["umount", "-l", folder])
