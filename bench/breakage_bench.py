"""Cost of the combined breakage check on Barrier I (2,305 bonds) sagging under gravity.

    /usr/bin/python3 -m bench.breakage_bench        -> bench/breakage_results.json

Runs the same scene with strengths (the check engine present) and without (unbreakable: no
engine), and times one full check directly."""
import json
import math
import pathlib
import time

from base.materials import BondProperties
from base.scene import Barrier, RunControl, Scene
from sim.build import build

STEPS = 3000


def timed(single_wire):
    from yade import O
    built = build(Scene(name="bench", barrier=Barrier(barrier_type="I", single_wire=single_wire),
                        run=RunControl(end_time_s=1.0)))
    O.run(1000, True)  # past the collider's first sorts
    t0 = time.perf_counter()
    O.run(STEPS, True)
    return built, (time.perf_counter() - t0) / STEPS


def main():
    from yade import O
    _, per_step_plain = timed(BondProperties(sigma_c_Pa=math.inf, tau_c_Pa=math.inf))
    breakable, per_step_check = timed(BondProperties())
    bonds = len(breakable.placed.bond_body_ids)
    checks0 = breakable.breakage.checks
    t0 = time.perf_counter()
    for _ in range(20):
        breakable.breakage()
    per_check = (time.perf_counter() - t0) / 20
    O.run(STEPS, True)
    checks_per_step = (breakable.breakage.checks - checks0 - 20) / STEPS
    out = {"bonds": bonds, "dt_s": breakable.dt_s,
           "wall_per_step_with_check_s": per_step_check,
           "wall_per_step_unbreakable_s": per_step_plain,
           "overhead_ratio": per_step_check / per_step_plain,
           "one_check_s": per_check, "one_check_per_bond_s": per_check / bonds,
           "checks_per_step": checks_per_step,
           "check_cost_per_bond_per_step_s": per_check / bonds * checks_per_step}
    path = pathlib.Path(__file__).with_name("breakage_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
