"""How dense the packer gets (``sim.packing``, the cache bypassed) against the bound that
``DebrisSpec`` checks before packing (``base.debris.estimated_max_solid_fraction``): for
mixtures of several size ratios and blocks of several sizes, the packer is run at the bound
with three seeds (each must succeed), then above it in steps of STEP_PHI with seed 0's own
start only (no further draws) until it gives up, so the file records how much reachable
range the bound leaves unused.

    /usr/bin/python3 -m bench.packing_reach      -> bench/packing_reach_results.json
"""
import json
import os
import pathlib
import time

from base.debris import DebrisSpec, estimated_max_solid_fraction
from base.validate import ParameterError
import sim.packing as packing
from sim.packing import make_packing

STEP_PHI = 0.005
MAX_STEPS_ABOVE = 6
SEEDS_AT_BOUND = (0, 1, 2)
# (diameters_m, mass_fractions, block_m): the paper's 1:2 mixture, one size, 1:4 and 2:3
CASES = (
    ((0.04, 0.08), (0.2, 0.8), (0.4, 0.35, 0.4)),
    ((0.04, 0.08), (0.2, 0.8), (0.6, 0.525, 0.6)),
    ((0.04,), (1.0,), (0.3, 0.3, 0.3)),
    ((0.02,), (1.0,), (0.3, 0.3, 0.3)),
    ((0.02, 0.08), (0.2, 0.8), (0.4, 0.35, 0.4)),
    ((0.04, 0.06), (0.5, 0.5), (0.4, 0.35, 0.4)),
)


def attempt(diameters_m, mass_fractions, block_m, phi, seed):
    """One packing, the DebrisSpec check bypassed (the bench probes above the bound)."""
    spec = DebrisSpec(diameters_m=diameters_m, mass_fractions=mass_fractions, block_m=block_m,
                      solid_fraction=0.3, seed=seed)
    object.__setattr__(spec, "solid_fraction", float(phi))
    t0 = time.perf_counter()
    try:
        p = make_packing(spec, use_cache=False)
        return {"phi": phi, "seed": seed, "reached": True, "spheres": int(sum(p.counts)),
                "iterations": p.iterations, "wall_s": time.perf_counter() - t0}
    except ParameterError:
        return {"phi": phi, "seed": seed, "reached": False, "wall_s": time.perf_counter() - t0}


def case(diameters_m, mass_fractions, block_m):
    probe = DebrisSpec(diameters_m=diameters_m, mass_fractions=mass_fractions, block_m=block_m,
                       solid_fraction=0.3)
    bound = estimated_max_solid_fraction(probe)
    row = {"diameters_m": list(diameters_m), "mass_fractions": list(mass_fractions),
           "block_m": list(block_m), "bound": bound, "at_bound": [], "above": []}
    for seed in SEEDS_AT_BOUND:
        row["at_bound"].append(attempt(diameters_m, mass_fractions, block_m, bound, seed))
        print(row["at_bound"][-1], flush=True)
    draws, packing.MAX_DRAWS = packing.MAX_DRAWS, 1
    for k in range(1, MAX_STEPS_ABOVE + 1):
        row["above"].append(attempt(diameters_m, mass_fractions, block_m, bound + k * STEP_PHI, 0))
        print(row["above"][-1], flush=True)
        if not row["above"][-1]["reached"]:
            break
    packing.MAX_DRAWS = draws
    reached = [a["phi"] for a in row["at_bound"] + row["above"] if a["reached"]]
    row["highest_reached"] = max(reached) if reached else None
    return row


def main():
    rows = []
    for c in CASES:
        print(c, flush=True)
        rows.append(case(*c))
    out = pathlib.Path(__file__).with_name("packing_reach_results.json")
    out.write_text(json.dumps({"rows": rows, "load_average_1_5_15": os.getloadavg()}, indent=2))


if __name__ == "__main__":
    main()
