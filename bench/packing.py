"""What a packing costs to generate (``sim.packing``, the cache bypassed): spheres, FIRE
iterations and wall time for the default block at three solid fractions and for the study
preset's block at its densest target with three seeds (the iterations depend on the seed
near the jamming density).

    /usr/bin/python3 -m bench.packing      -> bench/packing_results.json
"""
import json
import os
import pathlib
import time

from base.debris import DebrisSpec
from sim.packing import make_packing

DEFAULT_BLOCK_M = (1.2, 1.05, 1.2)
STUDY_BLOCK_M = (0.6, 0.525, 0.6)
CASES = ([(DEFAULT_BLOCK_M, phi, 0) for phi in (0.0739, 0.4983, 0.6041)]
         + [(STUDY_BLOCK_M, 0.6041, seed) for seed in (0, 1, 2)])


def point(block_m, solid_fraction, seed):
    spec = DebrisSpec(solid_fraction=solid_fraction, block_m=block_m, seed=seed)
    t0 = time.perf_counter()
    p = make_packing(spec, use_cache=False)
    return {"block_m": list(block_m), "solid_fraction": solid_fraction, "seed": seed,
            "spheres": int(sum(p.counts)), "iterations": p.iterations,
            "wall_s": time.perf_counter() - t0}


def main():
    rows = []
    for case in CASES:
        rows.append(point(*case))
        print(rows[-1], flush=True)
    out = pathlib.Path(__file__).with_name("packing_results.json")
    out.write_text(json.dumps({"rows": rows, "load_average_1_5_15": os.getloadavg()}, indent=2))


if __name__ == "__main__":
    main()
