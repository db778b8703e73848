"""What a DEM step holds while the paper-scale debris flows, per numerics: grains in contact,
the collider's pairs, how often the collider sorts, and the step's wall time.

    /usr/bin/python3 -m bench.flow_contacts [--presets design paper_fast] [--end-s 1.2]
                                            [--every-s 0.1]   -> bench/flow_contacts_results.json

Each preset's 35 deg debris (phi 0.4983, Barrier I, Table 1 geometry) runs dry from the
release to ``--end-s`` in a fresh process on one OpenMP thread, its reporters and checks as
built; every ``--every-s`` of simulated time it records the real interactions (contacts and
bonds), all the collider's pairs, the collider's sorts so far (``InsertionSortCollider.
numAction``) and the wall time of the last window per step. The counts do not depend on the
machine or on what else runs on it; the times do (compare them within one run of this bench).
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time


def measure(preset, end_s, every_s):
    from yade import O
    from sim import debris_impact
    from sim.build import build
    out_dir = tempfile.mkdtemp(prefix=f"flow_contacts_{preset}_")
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset, "fluid": "dry",
         "out_dir": out_dir}
    built = build(debris_impact.scene_from_params(p))
    collider = O.labeledEngine("collider")
    rows, t_next = [], every_s
    while t_next <= end_s + 1e-9:
        n = max(1, round((t_next - O.time) / O.dt))
        sorts0, t0 = collider.numAction, time.perf_counter()
        O.run(n, True)
        wall = time.perf_counter() - t0
        real = sum(1 for i in O.interactions if i.isReal)
        rows.append({"time_s": O.time, "steps": n, "ms_per_step": 1e3 * wall / n,
                     "real_interactions": real, "interactions": len(O.interactions),
                     "sorts_per_100_steps": 100.0 * (collider.numAction - sorts0) / n,
                     "bodies": len(O.bodies)})
        t_next += every_s
    built.writer.close()
    return {"preset": preset, "dt_s": O.dt, "verlet_dist": collider.verletDist, "rows": rows}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presets", nargs="+", default=["design", "paper_fast"])
    ap.add_argument("--end-s", type=float, default=1.2)
    ap.add_argument("--every-s", type=float, default=0.1)
    ap.add_argument("--one", help=argparse.SUPPRESS)       # the child: measure one preset, print JSON
    a = ap.parse_args(argv)
    if a.one:
        print("RESULT " + json.dumps(measure(a.one, a.end_s, a.every_s)))
        return 0
    repo = pathlib.Path(__file__).resolve().parents[1]
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=str(repo))
    out = {"date": time.strftime("%Y-%m-%d"), "end_s": a.end_s, "runs": []}
    for preset in a.presets:
        res = subprocess.run([sys.executable, "-m", "bench.flow_contacts", "--one", preset, "--end-s", str(a.end_s),
                              "--every-s", str(a.every_s)], cwd=repo, env=env, capture_output=True, text=True, check=True)
        run = json.loads(next(ln for ln in res.stdout.splitlines() if ln.startswith("RESULT "))[7:])
        out["runs"].append(run)
        for r in run["rows"]:
            print(f"{preset:11s} t={r['time_s']:.2f} s  {r['ms_per_step']:6.2f} ms/step  real {r['real_interactions']:6d}  "
                  f"pairs {r['interactions']:6d}  sorts/100 steps {r['sorts_per_100_steps']:5.1f}", flush=True)
    path = repo / "bench" / "flow_contacts_results.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
