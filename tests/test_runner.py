"""The study runner (studies/runner.py) on this machine: the `local` executor runs a smoke table
and nothing it starts listens on a port; a loopback Dask cluster runs the same table with one
worker killed mid-row (the row resumes on the other worker, every row once, no report lost
or doubled); the Slurm script's per-task command for two task ids, and a real Slurm when one
can be started here. Rows are the dry `test` preset (seconds each)."""
import fcntl
import os
import re
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from base.validate import ParameterError
from studies import runner, runs as R
from studies.clusters import ClusterUnavailable, LocalSlurm, LoopbackDask
from studies.ports import PortWatch, snapshot

pytestmark = pytest.mark.xdist_group("test_runner")   # module fixtures: one worker runs the file

TABLE = os.path.join(R.REPO, "studies", "group1_slope", "smoke.table")
RUN_TIMEOUT_S = 300


def _runner(*args, env=None, **kw):
    return subprocess.Popen([runner.PYTHON, "-m", "studies.runner", *args], cwd=R.REPO, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            env=dict(os.environ, **(env or {})), **kw)


def _reports(h5):
    with h5py.File(h5, "r") as f:
        return f["series/impact/time_s"][:, 0]


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """The smoke table on `local`, 2 jobs, under a port watch of the runner's process tree."""
    pytest.importorskip("yade")
    out = tmp_path_factory.mktemp("local")
    t0 = time.time()
    proc = _runner("run", TABLE, "-e", "local", "-j", "2", "--out", str(out), "--progress-s", "2")
    with PortWatch([proc.pid]) as watch:
        stdout, _ = proc.communicate(timeout=RUN_TIMEOUT_S)
    print(stdout)
    return dict(out=out, rc=proc.returncode, stdout=stdout, watch=watch, wall_s=time.time() - t0,
                rows=runner.plan(TABLE, str(out)).rows)


def test_local_runs_the_smoke_table_and_opens_no_port(local_run):
    assert local_run["rc"] == 0, local_run["stdout"]
    rows = local_run["rows"]
    for r in rows:
        assert runner.row_state(r) == "done", r
        assert local_run["stdout"].count(f"done line {r.line} ") == 1
    watch = local_run["watch"]
    # the watch saw both scene processes while they ran (run by YADE's Python, not the launcher)
    scenes = [c for c in watch.commands.values() if c.endswith("yade_scripts/debris_impact.py")]
    assert watch.samples > 20 and len(scenes) == 2, (watch.samples, watch.commands)
    assert all(c.startswith(f"{runner.PYTHON} ") for c in scenes), scenes
    assert watch.tree == set(), f"the project listened on {sorted(watch.tree)}"
    assert os.path.isfile(os.path.join(local_run["out"], "summary.md"))
    assert re.search(r"2/2 rows done, 0 running, 0 failed, 0 to go", local_run["stdout"])


def test_the_port_watch_sees_a_listening_child():
    """The check above can fail: a child that listens on a loopback port is seen."""
    code = "import socket, time; s = socket.socket(); s.bind(('127.0.0.1', 0)); s.listen(); time.sleep(1.5)"
    with PortWatch([os.getpid()]) as watch:
        subprocess.run([runner.PYTHON, "-c", code], check=True)
    assert any(a == "127.0.0.1" for a, _, _ in watch.tree), watch.tree


def test_a_finished_table_is_skipped(local_run):
    before = {r.stem: os.path.getsize(r.log) for r in local_run["rows"]}
    proc = _runner("run", TABLE, "--out", str(local_run["out"]), "--no-summary")
    stdout, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, stdout
    assert stdout.count("skipped line") == 2, stdout
    assert before == {r.stem: os.path.getsize(r.log) for r in local_run["rows"]}   # no scene started


def test_a_kept_row_holds_what_the_summaries_read_and_counts_as_done(local_run, tmp_path):
    """--keep writes a done row with only its last snapshot; a row whose results folder lost its file
    but whose kept copy is there is done: skipped without starting its scene, summarised the same."""
    import dataclasses
    done = local_run["rows"][0]
    row = dataclasses.replace(done, kept=str(tmp_path / "kept" / os.path.basename(done.h5)), keep=True)
    assert runner.run_row(row)["status"] == "skipped" and os.path.isfile(row.kept)
    with h5py.File(done.h5, "r") as full, h5py.File(row.kept, "r") as kept:
        last = max(full["snapshots"])
        assert len(full["snapshots"]) > 1 and list(kept["snapshots"]) == [last]
        for name in full["snapshots"][last]:
            np.testing.assert_array_equal(full["snapshots"][last][name][()], kept["snapshots"][last][name][()])
        assert dict(full.attrs).keys() == dict(kept.attrs).keys()
        names = []
        full.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) and not n.startswith("snapshots/") else None)
        assert any(n.startswith("final/") for n in names) and any(n.startswith("series/") for n in names)
        for name in names:
            np.testing.assert_array_equal(full[name][()], kept[name][()], err_msg=name)
            assert dict(full[name].attrs) == dict(kept[name].attrs), name
    assert os.path.getsize(row.kept) < os.path.getsize(done.h5)
    lost = dataclasses.replace(row, h5=str(tmp_path / "results" / os.path.basename(done.h5)),
                               out_dir=str(tmp_path / "results"))
    assert runner.row_state(lost) == "done"
    assert runner.run_row(lost)["status"] == "skipped" and not os.path.exists(lost.h5)
    assert R.metrics(R.load_run(row.kept)) == R.metrics(R.load_run(done.h5))
    study = os.path.join(R.REPO, "studies", "failure_strength")
    assert R.kept_folder(study) == os.path.join(study, "kept")
    assert R.kept_folder(study, os.path.join(study, "design.table")) == os.path.join(study, "kept_design")


def test_a_failed_row_is_reported_and_the_others_go_on(tmp_path):
    pytest.importorskip("yade")
    rows = runner.plan(TABLE, str(tmp_path)).rows
    os.makedirs(rows[0].h5)   # its HDF5 file cannot be written
    proc = _runner("run", TABLE, "-j", "2", "--out", str(tmp_path), env={"DEBRISFLOW_MAX_STEPS": "300"})
    stdout, _ = proc.communicate(timeout=RUN_TIMEOUT_S)
    assert proc.returncode == 1, stdout
    assert f"FAILED line {rows[0].line} " in stdout and "OutputError" in stdout, stdout   # its log's tail
    assert runner.row_state(rows[0]) == "failed" and runner.row_state(rows[1]) == "done"
    assert "1 failed" in stdout


def test_a_row_runs_the_code_of_the_runners_checkout(tmp_path, monkeypatch):
    """Two checkouts on one machine share /usr/bin/python3's .pth (the last `make setup` wins):
    a row's process imports the checkout whose runner started it, not the other one."""
    other = tmp_path / "other_checkout"
    (other / "sim").mkdir(parents=True)
    (other / "sim" / "__init__.py").write_text("")
    monkeypatch.setenv("PYTHONPATH", str(other))     # ahead of any .pth, as the other checkout's would be
    out = subprocess.run([runner.PYTHON, "-c", "import sim; print(sim.__file__)"], cwd=tmp_path, text=True,
                         capture_output=True, env=runner.row_env("table:1", 1), check=True).stdout
    assert out.strip() == os.path.join(R.REPO, "sim", "__init__.py")


def test_unknown_executor_lists_the_valid_ones():
    with pytest.raises(ParameterError, match=r"'dask', 'local', 'none', 'slurm'"):
        runner.executor("yade-batch")
    with pytest.raises(ParameterError, match="--scheduler"):
        runner.executor("dask")


def test_progress_line_eta_from_the_rows_rates(tmp_path):
    """One row running at 25 % after 10 s (30 s left, 40 s a row), one to start: 70 s on one
    slot, 35 s on two."""
    rows = runner.plan(TABLE, str(tmp_path)).rows
    os.makedirs(os.path.dirname(rows[0].lock))
    with open(rows[0].log, "w") as f:
        f.write("[progress] t=0.25 s (25.0 %) wall=10.0 s ETA=30 s 100 steps/s\n")
    with open(rows[0].lock, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        assert runner.progress_line(rows, {}, 1).endswith("0/2 rows done, 1 running, 0 failed, 1 to go; ETA 70 s")
        assert runner.progress_line(rows, {}, 2).endswith("ETA 35 s")


# ---------------------------------------------------------------------------------------
# Dask: a scheduler and two workers on 127.0.0.1

@pytest.fixture
def dask_cluster(tmp_path):
    try:
        with LoopbackDask(tmp_path / "dask", workers=2) as cluster:
            yield cluster
    except ClusterUnavailable as why:
        pytest.skip(str(why))


def test_dask_runs_the_smoke_table_with_a_worker_killed_mid_row(dask_cluster, local_run, tmp_path):
    out = tmp_path / "out"
    rows = runner.plan(TABLE, str(out)).rows
    workers = {w.pid: w for w in dask_cluster.workers}
    proc = _runner("run", TABLE, "-e", "dask", "--scheduler", dask_cluster.address, "--out", str(out),
                   "--progress-s", "2")
    killed = None
    with PortWatch([proc.pid, *workers], exclude=[dask_cluster.scheduler.pid, *workers]) as watch:
        deadline = time.time() + RUN_TIMEOUT_S
        while killed is None and time.time() < deadline and proc.poll() is None:
            for r in rows:   # a row that has started stepping: kill its worker
                text = open(r.log).read() if os.path.isfile(r.log) else ""
                m = re.search(r"on \S+ \(pid (\d+)\), from the start", text)
                if m and "[debris_impact] preset" in text and int(m.group(1)) in workers:
                    time.sleep(1.0)
                    killed = (r, int(m.group(1)))
                    workers[killed[1]].send_signal(signal.SIGKILL)
                    break
            time.sleep(0.2)
        stdout, _ = proc.communicate(timeout=RUN_TIMEOUT_S)
    print(stdout)
    assert killed is not None, "no row started on a worker"
    assert proc.returncode == 0, stdout
    row, pid = killed
    log = open(row.log).read()
    assert "resumed from" in log and log.count("[runner] done") == 1, log
    for r in rows:
        assert stdout.count(f"done line {r.line} ") == 1, stdout   # every row once
        assert runner.row_state(r) == "done"
        # nothing lost, nothing doubled: the same report times as the uninterrupted local run
        mine, theirs = _reports(r.h5), _reports(next(x.h5 for x in local_run["rows"] if x.stem == r.stem))
        assert len(mine) == len(theirs) and np.all(np.diff(mine) > 0), (len(mine), len(theirs))
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
    assert watch.tree == set(), f"the project listened on {sorted(watch.tree)}"
    cluster = {dask_cluster.scheduler.pid, *workers}
    print("ports the cluster holds:", sorted((a, port) for a, port, pid, _ in snapshot() if pid in cluster))


# ---------------------------------------------------------------------------------------
# Slurm

def test_slurm_script_runs_a_row_per_task_id(tmp_path):
    pytest.importorskip("yade")
    p = runner.plan(TABLE, str(tmp_path))
    script = runner.write_slurm_script(p)
    text = open(script).read()
    assert f"#SBATCH --array=0-{len(p.rows) - 1}" in text and "studies.runner row" in text
    env = dict(os.environ, DEBRISFLOW_MAX_STEPS="300")
    for task, r in enumerate(p.rows):
        out = subprocess.run(["bash", script], env=dict(env, SLURM_ARRAY_TASK_ID=str(task)), capture_output=True,
                             text=True, timeout=RUN_TIMEOUT_S)
        assert out.returncode == 0, out.stdout + out.stderr
        assert f"done line {r.line} " in out.stdout
        assert runner.row_state(r) == "done" and f"{TABLE}:{r.line} on" in open(r.log).read()
    again = subprocess.run(["bash", script], env=dict(env, SLURM_ARRAY_TASK_ID="0"), capture_output=True, text=True)
    assert f"skipped line {p.rows[0].line} " in again.stdout


def test_a_row_runs_as_planned_after_its_table_is_edited(tmp_path, monkeypatch):
    """A line inserted above the rows after planning moves every row down: the planned row
    still runs (not the one now on its old line), and a Slurm task that finds another row on
    its line refuses to run it."""
    pytest.importorskip("yade")
    table = tmp_path / "smoke.table"
    table.write_text(open(TABLE).read())
    out = tmp_path / "out"
    first, second = runner.plan(str(table), str(out), study="group1_slope").rows[:2]
    table.write_text("# an edit above the rows\n" + table.read_text())
    monkeypatch.setenv("DEBRISFLOW_MAX_STEPS", "300")
    assert runner.run_row(second)["status"] == "done"
    assert runner.row_state(second) == "done" and runner.row_state(first) == "pending"
    task = subprocess.run([runner.PYTHON, "-m", "studies.runner", "row", str(table), "--study", "group1_slope",
                           "--out", str(out), "--line", str(second.line), "--description", second.description],
                          cwd=R.REPO, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    assert task.returncode == 2 and "the table was edited" in task.stderr, task.stdout + task.stderr


@pytest.fixture
def slurm(tmp_path):
    """munged, slurmctld and slurmd on this host, or a skip that says why not."""
    try:
        with LocalSlurm(tmp_path / "slurm") as env:
            yield env
    except ClusterUnavailable as why:
        pytest.skip(str(why))


def test_slurm_runs_the_smoke_table_for_real(slurm, tmp_path):
    """The one-host Slurm's daemons listen on loopback only (CommunicationParameters
    NoCtldInAddrAny, NoInAddrAny), and the array job and its summary job complete."""
    pytest.importorskip("yade")
    from studies.ports import snapshot
    daemons = [(a, p, cmd) for a, p, _, cmd in snapshot() if "slurm" in cmd]
    assert daemons and all(a == "127.0.0.1" for a, _, _ in daemons), daemons
    out = tmp_path / "out"
    proc = _runner("run", TABLE, "-e", "slurm", "--wait", "--out", str(out), "--progress-s", "5",
                   env=dict(slurm, DEBRISFLOW_MAX_STEPS="300"))
    stdout, _ = proc.communicate(timeout=RUN_TIMEOUT_S)
    print(stdout)
    assert proc.returncode == 0 and "array job" in stdout, stdout
    for r in runner.plan(TABLE, str(out)).rows:
        assert runner.row_state(r) == "done", open(r.log).read() if os.path.isfile(r.log) else r
    summary_logs = list(out.glob("slurm-summary-*.out"))
    assert summary_logs and "summary:" in summary_logs[0].read_text(), summary_logs
    assert (out / "summary.md").is_file()


def test_a_checkpoint_this_code_cannot_resume_is_set_aside_and_the_row_starts_again(tmp_path):
    """A checkpoint of another state version (an older checkout's) or of another scene makes
    the row start again, its files kept as *.stale and the reason in the log; one of this code
    and this scene is resumed."""
    import io
    import pickle
    from sim.checkpoint import STATE_VERSION
    row = runner.plan(TABLE, str(tmp_path)).rows[0]
    scene_file = row.checkpoint[:-len(".pkl")] + ".yade.bz2"
    for state, resumed in (({"version": STATE_VERSION - 1, "scene": row.scene_json}, False),
                           ({"version": STATE_VERSION, "scene": row.scene_json + " "}, False),
                           ({"version": STATE_VERSION, "scene": row.scene_json}, True)):
        with open(row.checkpoint, "wb") as f:
            pickle.dump(state, f)
        open(scene_file, "w").close()
        log = io.StringIO()
        assert runner.resumes(row, log) is resumed
        assert os.path.isfile(row.checkpoint) is resumed and os.path.isfile(scene_file) is resumed
        if not resumed:
            assert "set aside" in log.getvalue() and os.path.isfile(row.checkpoint + ".stale")
            assert os.path.isfile(scene_file + ".stale")
