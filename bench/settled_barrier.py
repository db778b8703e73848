"""What settling the net costs, the sag it settles to, and how still it stays (issue 12 item 10).

    /usr/bin/python3 -m bench.settled_barrier [preset ...]   -> bench/settled_barrier_results.json

For each debris-impact preset, its net alone (the preset's channel, barrier and run numerics,
no debris) is built twice in a fresh process: settled (the preset's settle_unbalanced_ratio)
and unstressed (0). Each then runs ``RING_S`` under gravity, the time the paper-scale debris
takes to reach the net; the largest elongation along x is read every ``SAMPLE_S``. Reported:
relaxation steps and CPU, the settled sag (largest elongation along x, centre span), and
the range of the largest elongation and the largest node speed over the ring."""
import json
import os
import pathlib
import subprocess
import sys

PRESETS = ("test", "quick", "study", "design", "paper")
RING_S = 0.9
SAMPLE_S = 0.005


def point(preset, settle):
    import dataclasses
    import numpy as np
    from yade import O
    from sim import debris_impact
    from sim.build import build
    from sim.clock import cpu_s
    from base.scene import Scene
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset}
    full = debris_impact.scene_from_params(p)
    barrier = full.barrier if settle else dataclasses.replace(full.barrier, settle_unbalanced_ratio=0.0)
    cpu0 = cpu_s()
    built = build(Scene.in_channel(full.channel, barrier=barrier, run=full.run))
    build_cpu_s = cpu_s() - cpu0
    placed = built.placed
    ids = [int(i) for i in placed.body_ids]
    x0 = placed.net.nodes[:, 0]
    every = max(1, int(round(SAMPLE_S / O.dt)))
    elong, speed = [], 0.0
    cpu1 = cpu_s()
    while O.time < RING_S:
        O.run(every, True)
        elong.append(float(np.max(np.array([O.bodies[i].state.pos[0] for i in ids]) - x0)))
        speed = max(speed, max(O.bodies[i].state.vel.norm() for i in ids))
    s = built.settled
    return {"preset": preset, "settled": settle, "nodes": len(ids), "bonds": len(placed.bond_body_ids),
            "settle_unbalanced_ratio_target": full.barrier.settle_unbalanced_ratio if settle else 0.0,
            "settle_steps": s.steps if s else 0, "settle_cpu_s": s.cpu_s if s else 0.0,
            "build_cpu_s": build_cpu_s,
            "settled_max_elongation_x_m": s.max_elongation_x_m if s else 0.0,
            "settled_centre_sag_x_m": s.centre_sag_x_m if s else 0.0,
            "dt_s": O.dt, "ring_s": RING_S, "ring_cpu_s": cpu_s() - cpu1,
            "max_elongation_x_range_m": [min(elong), max(elong)],
            "max_elongation_x_range_after_0.1s_m": [min(elong[int(0.1 / SAMPLE_S):]),
                                                    max(elong[int(0.1 / SAMPLE_S):])],
            "max_node_speed_m_s": speed}


def main(presets):
    rows = []
    for preset in presets:
        for settle in (True, False):
            out = subprocess.run([sys.executable, "-c", f"import json, bench.settled_barrier as b; "
                                  f"print('RESULT', json.dumps(b.point({preset!r}, {settle})))"],
                                 capture_output=True, text=True, check=True,
                                 env={**os.environ, "OMP_NUM_THREADS": "1"})
            row = json.loads([l for l in out.stdout.splitlines() if l.startswith("RESULT")][-1][7:])
            print(json.dumps(row), flush=True)
            rows.append(row)
    path = pathlib.Path(__file__).with_name("settled_barrier_results.json")
    path.write_text(json.dumps(rows, indent=1) + "\n")
    print(f"-> {path}")


if __name__ == "__main__":
    main(sys.argv[1:] or PRESETS)
