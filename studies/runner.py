"""Run the rows of a table (a study's ``studies/<name>/*.table`` or any table of a scene script)
on an executor chosen by name, resumably, then make the study's summary and figures.

    /usr/bin/python3 -m studies.runner run TABLE [-e local|dask|slurm|none] [-j N] [--out DIR]
        [--scheduler tcp://HOST:8786] [--study NAME] [--script yade_scripts/X.py] [--lines 2,5]
    /usr/bin/python3 -m studies.runner row TABLE --line L [--out DIR]   # one row (a Slurm task's command)
    /usr/bin/python3 -m studies.runner status TABLE [--out DIR] [--summarize]

Executors (``EXECUTORS``):
- ``local``: N rows at a time, each a child process ``/usr/bin/python3 <scene script>`` (never
  the ``yade`` launcher, whose Python prompt and XMLRPC server listen on all interfaces): the
  run opens no port.
- ``dask``: an existing Dask cluster (``--scheduler``); a row is one task. The workers need this
  checkout and the results folder at the same paths (a shared file system); a row whose
  worker dies is run again by the scheduler on another worker and resumes from its checkpoint.
  Stopping the runner drops the rows not started; the running ones finish on their workers.
- ``slurm``: writes ``<out>/<table stem>.slurm.sh``, an array job of one task a row (each runs
  ``studies.runner row``), and submits it with ``sbatch`` where it exists, with the summary as
  a job that runs after it (``--wait``: follow it here until it ends).
- ``none``: lists the rows, their state and the command each would run; runs nothing.

Every executor runs a row through ``run_row``: a row whose HDF5 file is complete (in the results
folder, or kept: ``--keep``, ``studies.keep``) is skipped;
one with a checkpoint resumes from it (``resume True``, for scene scripts that take it and
rows that do not set it); a failed row is reported with its log's tail and the others go on.
A row holds ``<out>/.runner/<stem>.lock`` while it runs (its scene process inherits it), so a
second attempt at it (a dead worker's row rerun) waits until the first has stopped. Logs are
``<out>/<description>.log`` (as ``yade-batch --log @.log`` names them); the row's scene
process gets SIGTERM when the process that started it dies (it stops between steps and
writes a checkpoint).

Without ``--out``: a study table runs into ``studies/<name>/results/`` (``results_<stem>/`` for a
table other than the default, ``studies.runs.folder_for``); any other table into the
current folder, as yade-batch does.
"""
import argparse
import ctypes
import fcntl
import dataclasses
import functools
import importlib
import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor

from base.validate import ParameterError, check_choice

from . import runs as R
from .pending import complete
from .runs import folder_for

PYTHON = "/usr/bin/python3"   # YADE's interpreter; it starts none of the `yade` launcher's servers
# scene script (relative to the checkout) -> the module holding its DEFAULTS, PRESETS, scene_from_params
SCRIPTS = {"yade_scripts/debris_impact.py": "sim.debris_impact",
           "yade_scripts/cable_load_test.py": "sim.cable_test"}
LOG_TAIL_LINES = 20
PROGRESS_INTERVAL_S = 30.0
POLL_S = 0.2
RUNNER_DIR = ".runner"   # lock files and each row's one-row table, inside the results folder


@dataclasses.dataclass(frozen=True)
class Row:
    """One table row, as every executor hands it to ``run_row`` (absolute paths)."""
    table: str
    line: int
    description: str
    stem: str
    script: str
    out_dir: str
    h5: str
    checkpoint: str      # the Python-state file of the row's checkpoint (sim.checkpoint.paths)
    resumable: bool      # the script takes `resume` and the row leaves it to the runner
    threads: int
    scene_json: str = ""     # the row's scene (Scene.to_json): what its checkpoint must be of
    kept: str = ""           # its copy in the study's kept folder (studies.keep), "" outside the studies
    keep: bool = False       # write that copy once the row is done
    cells: tuple = ()        # ((column, text), ...) as planned: the row runs these, whatever the table holds then

    @property
    def done(self):
        return complete(self.h5) or bool(self.kept) and complete(self.kept)

    @property
    def log(self):
        return os.path.join(self.out_dir, f"{self.description}.log")

    @property
    def lock(self):
        return os.path.join(self.out_dir, RUNNER_DIR, f"{self.stem}.lock")


@dataclasses.dataclass(frozen=True)
class Plan:
    table: str
    script: str
    out_dir: str
    study_dir: str       # "" for a table outside the studies
    rows: tuple


def _study_of(table, study):
    if study:
        R.study_info(os.path.join(R.REPO, "studies", study))
        return os.path.join(R.REPO, "studies", study)
    parent = os.path.dirname(table)
    if os.path.dirname(parent) == os.path.join(R.REPO, "studies") and os.path.basename(parent) in R.STUDIES:
        return parent
    return ""


def _script_of(table, study_dir, script):
    if script:
        path = os.path.abspath(script if os.path.isabs(script) or os.path.isfile(script) else os.path.join(R.REPO, script))
    elif study_dir:
        path = os.path.join(R.REPO, R.STUDIES[os.path.basename(study_dir)]["script"])
    elif os.path.dirname(table) == os.path.join(R.REPO, "yade_scripts"):
        path = os.path.splitext(table)[0] + ".py"
    else:
        raise ParameterError(f"{table}: not a study's or a scene script's table; name the scene script "
                             f"with --script (one of {sorted(SCRIPTS)})")
    check_choice("script", os.path.relpath(path, R.REPO), SCRIPTS)
    return path


def plan(table, out_dir=None, study=None, script=None, lines=None, threads=R.ROW_OMP_THREADS, keep=False):
    """The rows of ``table`` as ``Row`` s, resolved as the scene script will (``studies.runs``);
    ``keep``: a finished row is also written to the study's kept folder (``studies.keep``)."""
    table = os.path.abspath(table)
    if not os.path.isfile(table):
        raise ParameterError(f"table {table!r}: no such file")
    study_dir = _study_of(table, study)
    script = _script_of(table, study_dir, script)
    mod = importlib.import_module(SCRIPTS[os.path.relpath(script, R.REPO)])
    from sim.checkpoint import paths
    name = "params.table" if study_dir and table == R.default_table(study_dir) else os.path.basename(table)
    kept_dir = R.kept_folder(study_dir, table) if study_dir else ""
    if keep and not kept_dir:
        raise ParameterError(f"--keep: {table} is not a study's table; only a study's rows are kept")
    if out_dir is None:
        if study_dir:
            out_dir = folder_for(study_dir, "results", name)
        else:
            out_dir = os.getcwd()
    out_dir = os.path.abspath(out_dir)
    raw = R.read_table(table)
    texts = R.read_table_raw(table)
    if lines:
        unknown = sorted(set(lines) - set(raw))
        if unknown:
            raise ParameterError(f"lines {unknown}: not rows of {table}; its rows are on lines {sorted(raw)}")
        raw = {k: v for k, v in raw.items() if k in lines}
    rows = []
    for line, values in sorted(raw.items()):
        try:
            scene = mod.scene_from_params(R.resolve(values, mod.DEFAULTS, mod.PRESETS))
        except (KeyError, ValueError) as err:
            raise ParameterError(f"{table}:{line}: {err}") from err
        rows.append(Row(table=table, line=line, description=values.get("description", f"line{line}"),
                        stem=scene.name, script=script, out_dir=out_dir,
                        h5=os.path.normpath(os.path.join(out_dir, scene.outputs.h5_path)),
                        checkpoint=os.path.normpath(os.path.join(out_dir, paths(scene)[1])),
                        resumable="resume" in mod.DEFAULTS and "resume" not in values, threads=threads,
                        scene_json=scene.to_json(), keep=keep, cells=tuple(texts[line].items()),
                        kept=os.path.join(kept_dir, os.path.basename(scene.outputs.h5_path)) if kept_dir else ""))
    return Plan(table=table, script=script, out_dir=out_dir, study_dir=study_dir, rows=tuple(rows))


# ---------------------------------------------------------------------------------------
# one row

def _row_table(row, resume):
    """A one-row table of the row's planned cells, with ``resume True`` when resuming (the scene
    script's own resume rule): an edit of the table after planning (a line inserted above)
    cannot make the row run another line."""
    cells = dict(row.cells, **({"resume": "True"} if resume else {}))
    path = os.path.join(row.out_dir, RUNNER_DIR, f"{row.stem}.table")
    with open(path + ".tmp", "w") as f:
        f.write("  ".join(cells) + "\n" + "  ".join(cells.values()) + "\n")
    os.replace(path + ".tmp", path)
    return f"{path}:2"


_libc = ctypes.CDLL(None, use_errno=True)
PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid):
    """In the child before exec: SIGTERM when the thread that started it dies (a killed
    worker or runner), so that the run checkpoints instead of running on as an orphan."""
    _libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent_pid:
        os.kill(os.getpid(), signal.SIGTERM)


_RUNNING = {}              # stem -> Popen of this process's running rows (SIGTERM on stop)
_RUNNING_LOCK = threading.Lock()


def _stopper(stop):
    """A signal handler: no row starts any more, the running ones get SIGTERM (they stop
    between two steps with a checkpoint)."""
    def handler(signum, frame):
        stop.set()
        with _RUNNING_LOCK:
            for proc in _RUNNING.values():
                proc.send_signal(signal.SIGTERM)
    return handler


def tail(path, n=LOG_TAIL_LINES):
    try:
        with open(path, "rb") as f:
            f.seek(max(0, os.path.getsize(path) - 16384))
            return "\n".join(f.read().decode(errors="replace").splitlines()[-n:])
    except OSError:
        return "(no log)"


def resumes(row, log):
    """Whether the row resumes from its checkpoint. One this code cannot resume (another state
    version, or another scene under the same name) is set aside, said in the log, and the row
    starts again."""
    from sim.checkpoint import set_aside, stale_reason
    if not (row.resumable and os.path.isfile(row.checkpoint)):
        return False
    why = stale_reason(row.checkpoint, row.scene_json)
    if why:
        set_aside(row.checkpoint)
        log.write(f"[runner] {row.checkpoint}: {why}; set aside (*.stale), the row starts again\n")
        return False
    return True


def row_env(batch, threads):
    """The environment of a row's scene process: its table line (YADE_BATCH), its OpenMP
    threads, and this checkout first on the path: the row runs this checkout's code, not
    whichever one the last `make setup` put in /usr/bin/python3's .pth."""
    path = os.pathsep.join(p for p in (R.REPO, os.environ.get("PYTHONPATH")) if p)
    return dict(os.environ, YADE_BATCH=batch, OMP_NUM_THREADS=str(threads), PYTHONPATH=path)


def run_row(row, stop=None):
    """Run (or skip, or resume) one row; returns a dict with its ``status`` (done, skipped,
    failed, stopped), timings (``wall_s`` of this call, ``child_wall_s`` of the scene process)
    and, when it failed, its log's tail. ``stop`` (an Event) set before the start: not run."""
    t0 = time.time()
    host = socket.gethostname()
    result = dict(line=row.line, description=row.description, stem=row.stem, host=host, pid=os.getpid(),
                  slot=f"{host}:{os.getpid()}:{threading.get_ident()}", resumed=False, child_wall_s=0.0, log=row.log)
    os.makedirs(os.path.dirname(row.lock), exist_ok=True)
    with open(row.lock, "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)   # an earlier attempt at this row stops (and checkpoints) first
        if row.done:
            _keep(row)
            return dict(result, status="skipped", wall_s=time.time() - t0)
        if stop is not None and stop.is_set():
            return dict(result, status="stopped", wall_s=time.time() - t0)
        with open(row.log, "a") as log:
            resume = resumes(row, log)
            batch = _row_table(row, resume)
            log.write(f"[runner] {row.table}:{row.line} on {host} (pid {os.getpid()}), "
                      f"{'resumed from ' + row.checkpoint if resume else 'from the start'}\n")
            log.flush()
            env = row_env(batch, row.threads)
            c0 = time.time()
            proc = subprocess.Popen([PYTHON, row.script], cwd=row.out_dir, env=env, stdin=subprocess.DEVNULL,
                                    stdout=log, stderr=subprocess.STDOUT, pass_fds=(lock.fileno(),),
                                    preexec_fn=functools.partial(_die_with_parent, os.getpid()))
            with _RUNNING_LOCK:
                _RUNNING[row.stem] = proc
            try:
                rc = proc.wait()
            finally:
                with _RUNNING_LOCK:
                    _RUNNING.pop(row.stem, None)
            child = time.time() - c0
            ok = rc == 0 and complete(row.h5)
            status = "done" if ok else ("stopped" if rc == -signal.SIGTERM or (stop is not None and stop.is_set())
                                        else "failed")
            log.write(f"[runner] {status}: exit code {rc} after {child:.1f} s\n")
            if ok and _keep(row):
                log.write(f"[runner] kept in {row.kept}\n")
    result.update(status=status, resumed=resume, child_wall_s=child, returncode=rc,
                  wall_s=time.time() - t0)
    if status != "done":
        result["log_tail"] = tail(row.log)
    return result


def _keep(row):
    """Write the kept copy of a done row when asked and not there yet; whether it wrote one."""
    if not row.keep or complete(row.kept) or not complete(row.h5):
        return False
    from .keep import keep_run
    keep_run(row.h5, row.kept)
    return True


def row_state(row):
    """done | running | failed | pending, from the row's files alone (wherever it ran)."""
    if row.done:
        return "done"
    if os.path.isfile(row.lock):
        with open(row.lock, "a") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return "running"
    marks = re.findall(r"^\[runner\] (\w+):", tail(row.log, 5), flags=re.M)
    return "failed" if marks and marks[-1] == "failed" else "pending"


# ---------------------------------------------------------------------------------------
# progress

_PROGRESS = re.compile(r"\[progress\] t=\S+ s \(([\d.]+) %\) wall=([\d.]+) s")


def _projection(row):
    """(seconds left, projected seconds in all) of a running row from its last progress line."""
    found = _PROGRESS.findall(tail(row.log, 50))
    if not found:
        return None
    pct, wall = (float(x) for x in found[-1])
    if pct <= 0:
        return None
    return wall * (100 - pct) / pct, wall * 100 / pct


def progress_line(rows, results, slots):
    """``rows done, running, failed, to go; ETA`` from the rows' own rates: running rows'
    progress lines, and the rows run so far for the rows still to start."""
    states = {r.stem: row_state(r) for r in rows}
    for stem, res in results.items():
        if res["status"] == "failed":
            states[stem] = "failed"
    n = {k: sum(1 for s in states.values() if s == k) for k in ("done", "running", "failed", "pending")}
    run = [_projection(r) for r in rows if states[r.stem] == "running"]
    run = [p for p in run if p is not None]
    took = [res["child_wall_s"] for res in results.values() if res["status"] == "done"]
    per_row = (sum(took) / len(took) if took else sum(p[1] for p in run) / len(run) if run else None)
    if n["pending"] + n["running"] == 0:
        eta = "ETA 0 s"
    elif per_row is None:
        eta = "ETA unknown (no row has reported its progress yet)"
    else:
        left = (sum(p[0] for p in run) + (n["running"] - len(run)) * per_row + n["pending"] * per_row) / max(1, slots)
        eta = f"ETA {left / 60:.1f} min" if left >= 120 else f"ETA {left:.0f} s"
    return (f"[runner] {n['done']}/{len(rows)} rows done, {n['running']} running, {n['failed']} failed, "
            f"{n['pending']} to go; {eta}")


def _report(res):
    what = f"line {res['line']} ({res['description']})"
    if res["status"] == "done":
        print(f"[runner] done {what} in {res['child_wall_s']:.1f} s on {res['host']}"
              + (" (resumed)" if res["resumed"] else ""), flush=True)
    elif res["status"] == "skipped":
        print(f"[runner] skipped {what}: {res['stem']}.h5 is complete (results or kept folder)", flush=True)
    elif res["status"] == "stopped":
        print(f"[runner] stopped {what}: the next run resumes it", flush=True)
    else:
        print(f"[runner] {res['status'].upper()} {what} (exit code {res.get('returncode')}); "
              f"the tail of {res['log']}:\n{res.get('log_tail', '')}", flush=True)


def collect(futures, rows, slots, progress_s):
    """Wait for ``futures`` ({future: row}, concurrent or Dask), reporting each row as it ends
    and a progress line every ``progress_s``; returns {stem: result}."""
    results, last = {}, time.time()
    while len(results) < len(futures):
        for fut, row in futures.items():
            if row.stem not in results and fut.done():
                try:
                    res = fut.result()
                except Exception as err:   # the executor lost the task (a cancelled or broken cluster)
                    res = dict(line=row.line, description=row.description, stem=row.stem, host="?",
                               status="failed", child_wall_s=0.0, resumed=False, log=row.log,
                               log_tail=f"{type(err).__name__}: {err}\n{tail(row.log)}")
                results[row.stem] = res
                _report(res)
        if time.time() - last >= progress_s and len(results) < len(futures):
            print(progress_line(rows, results, slots), flush=True)
            last = time.time()
        time.sleep(POLL_S)
    return results


# ---------------------------------------------------------------------------------------
# executors

class NoneExecutor:
    """Lists each row's state and the command it would run."""

    def __init__(self, **_):
        pass

    def run(self, plan_, progress_s):
        for r in plan_.rows:
            print(f"[runner] line {r.line} ({r.description}): {row_state(r)}; cd {shlex.quote(r.out_dir)} && "
                  f"YADE_BATCH={shlex.quote(r.table)}:{r.line} OMP_NUM_THREADS={r.threads} PYTHONPATH={shlex.quote(R.REPO)} "
                  f"{PYTHON} {shlex.quote(r.script)}")
        return None


class LocalExecutor:
    """``jobs`` rows at a time on this machine, each a child process; SIGTERM or Ctrl-C stops
    the running rows between two steps (with a checkpoint) and starts no other."""

    def __init__(self, jobs=1, **_):
        if jobs < 1:
            raise ParameterError(f"jobs={jobs!r}: must be at least 1")
        self.jobs = jobs

    def run(self, plan_, progress_s):
        stop = threading.Event()
        previous = {s: signal.signal(s, _stopper(stop)) for s in (signal.SIGTERM, signal.SIGINT)}
        try:
            with ThreadPoolExecutor(self.jobs) as pool:
                futures = {pool.submit(run_row, r, stop): r for r in plan_.rows}
                return collect(futures, plan_.rows, self.jobs, progress_s)
        finally:
            for s, h in previous.items():
                signal.signal(s, h)


class DaskExecutor:
    """Rows as tasks on an existing Dask cluster (``scheduler``: its address)."""

    def __init__(self, scheduler=None, **_):
        if not scheduler:
            raise ParameterError("executor 'dask' needs --scheduler ADDRESS (an existing cluster's scheduler, "
                                 "e.g. tcp://10.0.0.1:8786)")
        self.scheduler = scheduler

    def run(self, plan_, progress_s):
        from distributed import Client
        with Client(self.scheduler) as client:
            slots = max(1, sum(client.nthreads().values()))
            token = uuid.uuid4().hex[:8]
            futures = {client.submit(run_row, r, key=f"row-{r.stem}-{token}", pure=False): r for r in plan_.rows}
            return collect(futures, plan_.rows, slots, progress_s)


class SlurmExecutor:
    """An array job (one task a row) and a summary job after it; ``wait``: follow them."""
    makes_summary = True

    def __init__(self, wait=False, **_):
        self.wait = wait

    def run(self, plan_, progress_s):
        script = write_slurm_script(plan_)
        if shutil.which("sbatch") is None:
            print(f"[runner] wrote {script}; there is no sbatch here: on the cluster run `sbatch {script}`, "
                  f"then `{summary_command(plan_)}`", flush=True)
            return None
        jobs = [subprocess.run(["sbatch", "--parsable", script], check=True, capture_output=True,
                               text=True).stdout.strip().split(";")[0]]
        if plan_.study_dir:
            jobs.append(subprocess.run(["sbatch", "--parsable", f"--dependency=afterany:{jobs[0]}", "--job-name=summary",
                                        f"--output={plan_.out_dir}/slurm-summary-%j.out", f"--chdir={R.REPO}",
                                        "--wrap", summary_command(plan_)],
                                       check=True, capture_output=True, text=True).stdout.strip().split(";")[0])
        print(f"[runner] submitted {script}: array job {jobs[0]}"
              + (f", summary job {jobs[1]}" if len(jobs) > 1 else ""), flush=True)
        if not self.wait:
            return None
        last = time.time()
        while subprocess.run(["squeue", "-h", "-j", ",".join(jobs)], capture_output=True, text=True).stdout.strip():
            if time.time() - last >= progress_s:
                print(progress_line(plan_.rows, {}, 1), flush=True)
                last = time.time()
            time.sleep(1.0)
        return {r.stem: dict(line=r.line, description=r.description, stem=r.stem, status=row_state(r),
                             child_wall_s=0.0, resumed=False, log=r.log) for r in plan_.rows}


EXECUTORS = {"none": NoneExecutor, "local": LocalExecutor, "dask": DaskExecutor, "slurm": SlurmExecutor}


def executor(name, **options):
    check_choice("executor", name, EXECUTORS)
    return EXECUTORS[name](**options)


def _row_args(plan_):
    """The options that make ``studies.runner row`` resolve the table as this plan does."""
    args = ["--out", plan_.out_dir, "--script", plan_.script, "--threads", str(plan_.rows[0].threads if plan_.rows else 1)]
    if any(r.keep for r in plan_.rows):
        args.append("--keep")
    if plan_.study_dir:
        args += ["--study", os.path.basename(plan_.study_dir)]
    return args


def summary_command(plan_):
    return " ".join(shlex.quote(a) for a in [PYTHON, "-m", "studies.runner", "status", plan_.table, "--summarize",
                                              *_row_args(plan_)])


def write_slurm_script(plan_):
    """``<out>/<table stem>.slurm.sh``: task k runs the k-th row still to do; each task runs the
    same ``run_row`` the other executors do, so a finished row is skipped and a stopped one
    resumes (``--requeue``: a task whose node fails runs again)."""
    os.makedirs(plan_.out_dir, exist_ok=True)
    rows = [r for r in plan_.rows if row_state(r) != "done"] or list(plan_.rows)
    path = os.path.join(plan_.out_dir, os.path.splitext(os.path.basename(plan_.table))[0] + ".slurm.sh")
    cmd = " ".join(shlex.quote(a) for a in [PYTHON, "-m", "studies.runner", "row", plan_.table, *_row_args(plan_)])
    text = f"""#!/bin/bash
# {plan_.table}: one array task a row (written by studies.runner; rerun it to resume)
#SBATCH --job-name={os.path.splitext(os.path.basename(plan_.table))[0]}
#SBATCH --array=0-{len(rows) - 1}
#SBATCH --cpus-per-task={rows[0].threads if rows else 1}
#SBATCH --output={plan_.out_dir}/slurm-%A_%a.out
#SBATCH --chdir={R.REPO}
#SBATCH --requeue
set -euo pipefail
lines=({' '.join(str(r.line) for r in rows)})
descriptions=({' '.join(shlex.quote(r.description) for r in rows)})
exec {cmd} --line "${{lines[$SLURM_ARRAY_TASK_ID]}}" --description "${{descriptions[$SLURM_ARRAY_TASK_ID]}}"
"""
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, 0o755)
    return path


# ---------------------------------------------------------------------------------------
# summary

def summarize(plan_):
    """The study's summary and figures from the results folder (None outside the studies)."""
    if not plan_.study_dir:
        return None
    _, info = R.study_info(plan_.study_dir)
    if info["kind"] == "accuracy_cost":
        from .ladder import summarize_ladder
        return summarize_ladder(plan_.study_dir, plan_.out_dir, plan_.table)["summary"]
    from .summarize import summarize as summarize_study
    return summarize_study(plan_.study_dir, plan_.out_dir, plan_.table)["summary"]


def run(plan_, name="local", progress_s=PROGRESS_INTERVAL_S, summary=True, **options):
    """Run a plan's rows on the executor ``name``; returns {stem: result} (None when the rows
    run elsewhere: slurm without wait, none) after the summary, made once no row is left."""
    ex = executor(name, **options)
    t0 = time.time()
    print(f"[runner] {len(plan_.rows)} rows of {plan_.table} on {name} -> {plan_.out_dir}", flush=True)
    results = ex.run(plan_, progress_s)
    if results is None:
        return None
    print(progress_line(plan_.rows, results, 1).replace("; ETA 0 s", "") + f" in {time.time() - t0:.1f} s", flush=True)
    if summary and not getattr(ex, "makes_summary", False) and not any(row_state(r) in ("running", "pending") for r in plan_.rows):
        path = summarize(plan_)
        if path:
            print(f"[runner] summary: {path}", flush=True)
    return results


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    cmds = {"run": sub.add_parser("run", help="run the table's rows"),
            "row": sub.add_parser("row", help="run one row (what a Slurm array task runs)"),
            "status": sub.add_parser("status", help="each row's state; --summarize: the summary")}
    for p in cmds.values():
        p.add_argument("table")
        p.add_argument("--out", help="results folder (default: the study's, else the current folder)")
        p.add_argument("--study", help="the study the table belongs to (default: its folder's)")
        p.add_argument("--script", help="the scene script (default: the study's, or the table's namesake)")
        p.add_argument("--threads", type=int, default=R.ROW_OMP_THREADS, help="OMP_NUM_THREADS of each row")
        p.add_argument("--keep", action="store_true",
                       help="write each done row to the study's kept folder (studies.keep: commit it)")
    cmds["run"].add_argument("-e", "--executor", default="local", help=f"one of {sorted(EXECUTORS)}")
    cmds["run"].add_argument("-j", "--jobs", type=int, default=1, help="local: rows at a time")
    cmds["run"].add_argument("--scheduler", help="dask: the scheduler's address")
    cmds["run"].add_argument("--wait", action="store_true", help="slurm: follow the jobs until they end")
    cmds["run"].add_argument("--lines", help="only these table lines, e.g. 2,5")
    cmds["run"].add_argument("--progress-s", type=float, default=PROGRESS_INTERVAL_S)
    cmds["run"].add_argument("--no-summary", action="store_true")
    cmds["row"].add_argument("--line", type=int, required=True)
    cmds["row"].add_argument("--description", help="the row's description when it was submitted: refuse "
                                                   "to run another row if the table was edited since")
    cmds["status"].add_argument("--summarize", action="store_true")
    a = ap.parse_args(argv)
    try:
        lines = [a.line] if a.cmd == "row" else [int(x) for x in a.lines.split(",")] if getattr(a, "lines", None) else None
        p = plan(a.table, a.out, a.study, a.script, lines, a.threads, a.keep)
        if a.cmd == "row":
            if a.description is not None and p.rows[0].description != a.description:
                raise ParameterError(f"{a.table}:{a.line} is now {p.rows[0].description!r}, not the submitted "
                                     f"{a.description!r}: the table was edited; submit it again")
            stop = threading.Event()
            signal.signal(signal.SIGTERM, _stopper(stop))   # a batch system's stop
            res = run_row(p.rows[0], stop)
            _report(res)
            return 0 if res["status"] in ("done", "skipped") else 1
        if a.cmd == "status":
            for r in p.rows:
                print(f"line {r.line} ({r.description}): {row_state(r)}")
            print(progress_line(p.rows, {}, 1))
            summary = summarize(p) if a.summarize else None
            if summary:
                print(f"[runner] summary: {summary}")
            return 0 if all(row_state(r) == "done" for r in p.rows) else 3
        results = run(p, a.executor, a.progress_s, not a.no_summary, jobs=a.jobs, scheduler=a.scheduler, wait=a.wait)
    except ParameterError as err:
        print(f"studies.runner: {err}", file=sys.stderr)
        return 2
    return 0 if results is None or all(r["status"] in ("done", "skipped") for r in results.values()) else 1


if __name__ == "__main__":
    from studies.runner import main as importable_main   # so that Dask pickles run_row and Row by reference
    sys.exit(importable_main())
