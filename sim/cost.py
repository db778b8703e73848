"""What a run will cost in wall time, from rates measured on a machine (bench/cost_model.py
writes them to ``sim/cost_rates.json``):

    wall = steps (c_body B + c_interaction I) + exchanges (c_exchange + c_exchange_grain G)
           + exchanges max(0, c_solver + c_solver_cell C - the DEM's time between exchanges)

B bodies (grains and nodes), I interactions the collider keeps (bonds, contacts and pairs near
contact), G grains and C cells per exchange; the solver runs beside the DEM between exchanges
and adds only where its step outlasts the DEM's interval. I is estimated from the scene: the
bonds plus ``interactions_per_grain`` G, the mean over the calibration runs. Rates per thread
count; a run is predicted with the rates of its OpenMP threads."""
import json
import math
import os
import pathlib

RATES_PATH = pathlib.Path(__file__).with_name("cost_rates.json")


def load_rates(path=RATES_PATH):
    """The measured rates ({threads: {...}}, "machine", "date"), or None if none were measured."""
    try:
        return json.loads(pathlib.Path(path).read_text())
    except FileNotFoundError:
        return None


def threads():
    """The OpenMP threads YADE runs with here."""
    return int(os.environ.get("OMP_NUM_THREADS", "1") or 1)


def estimated_interactions(grains, bonds, rates):
    return bonds + rates["interactions_per_grain"] * grains


def dem_step_s(rates, *, bodies, interactions):
    """The DEM's wall time per step with B bodies and I interactions."""
    return rates["body_step_s"] * bodies + rates["interaction_step_s"] * interactions


def exchange_s(rates, grains):
    """The DEM side of one exchange: gather, porosity and drag, forces set back."""
    return rates["exchange_s"] + rates["exchange_grain_s"] * grains


def solver_s(rates, cells):
    """The solver's step between two exchanges."""
    return rates["solver_s"] + rates["solver_cell_s"] * cells


def predicted_wall_s(rates, *, steps, bodies, grains, bonds, exchanges=0, cells=0):
    """The run's stepping wall time in s (build, packing and settling not included)."""
    per_step = dem_step_s(rates, bodies=bodies, interactions=estimated_interactions(grains, bonds, rates))
    wall = steps * per_step
    if exchanges:
        dem_per_interval = per_step * steps / exchanges
        wall += exchanges * (exchange_s(rates, grains) + max(0.0, solver_s(rates, cells) - dem_per_interval))
    return wall


def describe_cost(steps, bodies, grains, bonds, exchanges=0, cells=0, n_threads=None):
    """'expected about N min (...)', or why no estimate can be given."""
    measured = load_rates()
    n = threads() if n_threads is None else n_threads
    if measured is None or str(n) not in measured["threads"]:
        return f"no cost estimate: no rates measured for {n} thread(s) (/usr/bin/python3 -m bench.cost_model)"
    wall = predicted_wall_s(measured["threads"][str(n)], steps=steps, bodies=bodies, grains=grains,
                            bonds=bonds, exchanges=exchanges, cells=cells)
    return (f"expected about {math.ceil(wall / 60)} min on {n} thread(s) at the rates measured on "
            f"{measured['machine']} ({measured['date']}; bare YADE {measured['bare_M_particle_steps_s']:.2g} M "
            f"particle-steps/s there)")
