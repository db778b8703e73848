"""What the study runner costs: the same 4-row table (``bench/runner_bench.table``, the dry
``test`` preset) on ``local`` with 1 and 2 jobs, on a loopback Dask cluster (2 workers of 1
thread), on it again with one worker killed mid-row, and on a one-host Slurm when one starts
here; each run's wall time, the runner's own time per row, and the ports its processes listened
on. -> ``bench/runner_results.json``

    /usr/bin/python3 -m bench.runner_bench

Definitions (per run): ``row_s`` is a row's scene process from start to exit (what yade-batch
would run too); a slot is one worker thread; ``overhead_per_row_s`` is the study's wall time less
the busiest slot's summed ``row_s``, over that slot's rows (for one job: the wall time less all
``row_s``, over 4); ``in_row_overhead_s`` the runner's own time inside ``run_row`` (lock, file
checks, start and wait), per row. ``cli_start_s`` is ``studies.runner run -e none`` (interpreter,
imports, reading the table): once per study, not per row.
"""
import json
import os
import pathlib
import re
import signal
import subprocess
import tempfile
import threading
import time

from bench.run_all import machine
from studies import runner
from studies.clusters import ClusterUnavailable, LocalSlurm, LoopbackDask
from studies.ports import PortWatch, snapshot

BENCH = pathlib.Path(__file__).parent
TABLE = BENCH / "runner_bench.table"
SCRIPT = "yade_scripts/debris_impact.py"
NO_PROGRESS_S = 1e9


def _stats(wall, results):
    rows = list(results.values())
    slots = {}
    for r in rows:
        slots.setdefault(r.get("slot", "?"), []).append(r["child_wall_s"])
    busiest = max(slots.values(), key=sum)
    mean_row = sum(r["child_wall_s"] for r in rows) / len(rows)
    per_row = (wall - sum(busiest)) / len(busiest)
    return {"wall_s": wall, "rows": len(rows), "statuses": sorted(r["status"] for r in rows),
            "slots": len(slots), "row_s": [round(r["child_wall_s"], 3) for r in rows], "mean_row_s": mean_row,
            "overhead_per_row_s": per_row, "overhead_percent_of_row": 100 * per_row / mean_row,
            "in_row_overhead_s": sum(r["wall_s"] - r["child_wall_s"] for r in rows) / len(rows),
            "resumed_rows": sum(bool(r["resumed"]) for r in rows),
            "row_by_stem": {r["stem"]: r["child_wall_s"] for r in rows}}


def _ports(watch, cluster_pids=()):
    cluster = set(cluster_pids)
    return {"project": sorted(f"{a}:{p} {c}" for a, p, c in watch.tree),
            "cluster": sorted(f"{a}:{p}" for a, p, pid, _ in snapshot() if pid in cluster)}


def _run(name, cluster_pids=(), exclude=(), kill=None, **options):
    out = tempfile.mkdtemp(prefix=f"runner_bench_{name}_")
    plan = runner.plan(str(TABLE), out, script=SCRIPT)
    killer = threading.Thread(target=kill, args=(plan,)) if kill else None
    with PortWatch([os.getpid(), *cluster_pids], exclude=exclude) as watch:
        ports = _ports(watch, cluster_pids)   # the cluster's, read while it runs (a killed worker's go)
        t0 = time.time()
        if killer:
            killer.start()
        results = runner.run(plan, name, progress_s=NO_PROGRESS_S, summary=False, **options)
        wall = time.time() - t0
        if killer:
            killer.join()
    if results is None or any(runner.row_state(r) != "done" for r in plan.rows):
        raise RuntimeError(f"{name}: rows not done ({out})")
    return dict(_stats(wall, results), ports=dict(_ports(watch), cluster=ports["cluster"]), out=out)


def _killer(workers, record):
    """Kill (SIGKILL) the worker of the first row that has started stepping, 1 s later."""
    def kill(plan):
        seen = {}
        while True:
            for r in plan.rows:
                text = open(r.log).read() if os.path.isfile(r.log) else ""
                m = re.search(r"\(pid (\d+)\), from the start", text)
                if m:
                    seen.setdefault(r.stem, time.time())
                if m and "[debris_impact] preset" in text and int(m.group(1)) in workers:
                    time.sleep(1.0)
                    workers[int(m.group(1))].send_signal(signal.SIGKILL)
                    record.update(row=r.stem, first_attempt_s=time.time() - seen[r.stem])
                    return
            time.sleep(0.1)
    return kill


def _slurm_run(daemons):
    """The table as an array job (jobs run under slurmd, not under this process)."""
    out = tempfile.mkdtemp(prefix="runner_bench_slurm_out_")
    plan = runner.plan(str(TABLE), out, script=SCRIPT)
    with PortWatch([os.getpid(), *daemons], exclude=daemons) as watch:
        ports = _ports(watch, daemons)
        t0 = time.time()
        runner.run(plan, "slurm", progress_s=NO_PROGRESS_S, summary=False, wait=True)
        wall = time.time() - t0
    return {"wall_s": wall, "rows_done": sum(runner.row_state(r) == "done" for r in plan.rows),
            "ports": dict(_ports(watch), cluster=ports["cluster"]), "out": out}


def dask_killed(ref):
    """The Dask run with one worker killed mid-row, against ``ref`` (the run without a kill)."""
    with LoopbackDask(tempfile.mkdtemp(prefix="runner_bench_dask_kill_"), workers=2) as c:
        k = {}
        r = _run("dask", c.pids, c.pids, kill=_killer({w.pid: w for w in c.workers}, k), scheduler=c.address)
    r["killed"] = k
    r["extra_wall_s"] = r["wall_s"] - ref["wall_s"]
    # the killed row's work lost: its attempt until the kill plus its resumed run, less an uninterrupted
    # row of the same run (the rows cost alike; the same run, because the machine's load varies)
    others = [t for stem, t in r["row_by_stem"].items() if stem != k["row"]]
    k["resumed_row_s"] = r["row_by_stem"][k["row"]]
    k["lost_row_s"] = k["first_attempt_s"] + k["resumed_row_s"] - sum(others) / len(others)
    log = open(next(x.log for x in runner.plan(str(TABLE), r["out"], script=SCRIPT).rows if x.stem == k["row"])).read()
    k["sigterm_at_sim_s"] = float(re.search(r"SIGTERM at t = ([0-9.eE+-]+) s", log).group(1))
    k["resumed_at_sim_s"] = float(re.search(r"resumed from \S+ at t = ([0-9.eE+-]+) s", log).group(1))
    return r


def main():
    res = {"table": str(TABLE.relative_to(BENCH.parent)), "preset": "test"}
    t0 = time.time()
    subprocess.run([runner.PYTHON, "-m", "studies.runner", "run", str(TABLE), "--script", SCRIPT, "-e", "none",
                    "--out", tempfile.mkdtemp()], check=True, capture_output=True, cwd=BENCH.parent)
    res["cli_start_s"] = time.time() - t0
    res["local_j1"] = _run("local", jobs=1)
    res["local_j2"] = _run("local", jobs=2)
    with LoopbackDask(tempfile.mkdtemp(prefix="runner_bench_dask_"), workers=2) as c:
        res["dask_2_workers"] = _run("dask", c.pids, c.pids, scheduler=c.address)
    res["dask_2_workers_one_killed"] = dask_killed(res["dask_2_workers"])
    slurm = LocalSlurm(tempfile.mkdtemp(prefix="runner_bench_slurm_"))
    try:
        with slurm as env:
            os.environ["SLURM_CONF"] = env["SLURM_CONF"]   # sbatch and squeue, run by the runner, find it
            try:
                res["slurm_local"] = _slurm_run(slurm.pids)
            finally:
                os.environ.pop("SLURM_CONF")
    except ClusterUnavailable as why:
        res["slurm_local"] = {"skipped": str(why)}
    res["machine"] = machine()
    res["load_average_1_5_15"] = os.getloadavg()   # other work on the machine: timings vary with it
    (BENCH / "runner_results.json").write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
