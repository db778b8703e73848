"""What running two jobs at once costs each of them on this machine, against one job alone.

    /usr/bin/python3 -m bench.contention [--repeats 5]   -> bench/contention_results.json

The same window as bench/dem_overhead.py (the dry `quick` 35 deg impact resumed at t = 1 s,
bare YADE: the project's engines dead, 20,000 steps), as interleaved repeats of three layouts:
one 1-thread job alone, two 1-thread jobs at once (a study's ``-j 2``), and one 2-thread job
alone. Per repeat: the slowdown of a job two at once over alone (each job's wall time over the
lone job's), the throughput of two at once over one 1-thread job alone (2 x lone / pair), and
the same for one 2-thread job. The medians over the repeats and their ranges are reported."""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time


def _start(out_dir, threads):
    code = f"from bench.dem_overhead import measure; measure({out_dir!r}, 'bare')"
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS=str(threads)))


def _wall_s(proc):
    out, _ = proc.communicate()
    if proc.returncode:
        raise RuntimeError(f"a window failed (exit {proc.returncode})")
    return json.loads(out.strip().splitlines()[-1])["wall_s"]


def _spread(values):
    v = sorted(values)
    return {"median": statistics.median(v), "min": v[0], "max": v[-1]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    dirs = [tempfile.mkdtemp(prefix="contention_") for _ in range(2)]
    for d in dirs:                  # each job its own copy of the state: the scene writes into its folder
        subprocess.run([sys.executable, "-c", f"from bench.dem_overhead import prepare; prepare({d!r})"],
                       check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    reps = []
    for _ in range(a.repeats):      # interleaved: the host's speed drifts
        alone = _wall_s(_start(dirs[0], 1))
        pair = [_start(d, 1) for d in dirs]
        pair_s = [_wall_s(p) for p in pair]
        two_threads = _wall_s(_start(dirs[0], 2))
        reps.append({"alone_1_thread_s": alone, "two_at_once_s": pair_s, "alone_2_threads_s": two_threads})
        print(f"[contention] alone {alone:.1f} s, two at once {pair_s[0]:.1f} / {pair_s[1]:.1f} s, "
              f"2 threads {two_threads:.1f} s", flush=True)
    results = {
        "scene": "quick, 35 deg, phi 0.4983, Barrier I, dry, from t = 1 s; bare YADE, 20,000 steps",
        "date": time.strftime("%Y-%m-%d"), "cpus": os.cpu_count(), "repeats": reps,
        "slowdown_two_at_once": _spread([max(r["two_at_once_s"]) / r["alone_1_thread_s"] for r in reps]),
        "throughput_two_at_once_over_one": _spread([2 * r["alone_1_thread_s"] / max(r["two_at_once_s"]) for r in reps]),
        "throughput_2_threads_over_1": _spread([r["alone_1_thread_s"] / r["alone_2_threads_s"] for r in reps]),
    }
    path = pathlib.Path(__file__).with_name("contention_results.json")
    path.write_text(json.dumps(results, indent=2))
    for key in ("slowdown_two_at_once", "throughput_two_at_once_over_one", "throughput_2_threads_over_1"):
        s = results[key]
        print(f"[contention] {key}: median {s['median']:.2f} (range {s['min']:.2f}-{s['max']:.2f})")


if __name__ == "__main__":
    main()
