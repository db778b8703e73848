"""Where the project's own engines spend their time, part by part, on the dry `quick` scene
during impact (t = 1 s, grains on the net, the scene of bench/dem_overhead.py): the breakage
check (calls, bonds read, the read's cost per bond) over STEPS steps, and each reporter's
report and each State quantity's read over REPORTS reports.

    /usr/bin/python3 -m bench.engine_parts     -> bench/engine_parts_results.json
"""
import collections
import json
import pathlib
import tempfile
import time

STEPS = 10000
REPORTS = 20


def _timed(table, key, f):
    def g(*a, **k):
        t = time.perf_counter()
        out = f(*a, **k)
        table[key] += time.perf_counter() - t
        return out
    return g


def main():
    from yade import O
    import __main__
    from sim import debris_impact
    from sim import reporters as rep
    from sim.build import build
    from sim.run import heap_frozen
    out_dir = tempfile.mkdtemp(prefix="engine_parts_")
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["quick"], "preset": "quick", "out_dir": out_dir}
    built = build(debris_impact.scene_from_params(p))
    O.run(int(1.0 / O.dt), True)

    brk, times = built.breakage, collections.defaultdict(float)
    brk.reader.read = _timed(times, "read_s", brk.reader.read)
    brk.reader.take_gone = _timed(times, "take_gone_s", brk.reader.take_gone)
    __main__._engine_parts_breakage = _timed(times, "call_s", brk)
    O.labeledEngine("bond_breakage").command = "_engine_parts_breakage()"
    calls0, reads0 = brk.checks, brk.bond_reads
    with heap_frozen():          # as sim.run steps
        t0 = time.perf_counter()
        O.run(STEPS, True)
        wall = time.perf_counter() - t0
    reads = brk.bond_reads - reads0
    breakage = {"steps": STEPS, "wall_s": wall, "ms_per_step": 1e3 * wall / STEPS, "bonds": len(brk.placed.bond_body_ids),
                "calls": brk.checks - calls0, "bond_reads": reads, "share_of_wall": times["call_s"] / wall,
                "read_us_per_bond": 1e6 * times["read_s"] / max(reads, 1),
                "parts_s": {k: v for k, v in times.items()}}
    O.labeledEngine("bond_breakage").command = "_debrisflow_built.breakage()"

    parts = collections.defaultdict(float)
    for q in rep.State.quantities():
        setattr(rep.State, "_read_" + q, _timed(parts, "read " + q, getattr(rep.State, "_read_" + q)))
    for r in built.dispatcher.reporters:
        r.report = _timed(parts, "report " + r.name, r.report)
    period = O.labeledEngine("reporters").iterPeriod
    with heap_frozen():
        t0 = time.perf_counter()
        for _ in range(REPORTS):
            O.run(period, True)
        wall = time.perf_counter() - t0
    reports = {"reports": REPORTS, "steps_between": period, "ms_per_step": 1e3 * wall / (REPORTS * period),
               "ms_per_report": {k: 1e3 * v / REPORTS for k, v in sorted(parts.items(), key=lambda kv: -kv[1]) if v > 0}}
    res = {"date": time.strftime("%Y-%m-%d"), "scene": "quick, 35 deg, phi 0.4983, Barrier I, dry, from t = 1 s",
           "breakage": breakage, "reporters": reports}
    path = pathlib.Path(__file__).with_name("engine_parts_results.json")
    path.write_text(json.dumps(res, indent=2))
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
