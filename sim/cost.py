"""What a run will cost in wall time, from rates measured on a machine (bench/cost_model.py
writes them to ``sim/cost_rates.json``):

    wall = steps c_dem(I) I + exchanges t_exchange(G)
           + exchanges max(0, t_solver(C) - the DEM's time between exchanges)

I interactions the collider keeps (bonds, contacts and pairs near contact), G grains and C
cells per exchange. None of the three is linear in its size on these machines: c_dem(I), the
DEM's time per interaction and step (its bodies' share included), is highest in the smallest
scenes (the engines' fixed cost per step) and rises again in the largest (the caches no
longer hold them); the exchange's time t_exchange(G) is flat up to about a thousand grains.
Each is therefore measured at a few sizes and interpolated between them in log-log, held
beyond the ends. The solver runs beside the DEM between exchanges and adds only where its step
outlasts the DEM's interval. I is estimated from the scene: the bonds plus n(G) G, with the
interactions per grain n(G) measured and interpolated the same way. Rates per thread count;
a run is predicted with the rates of its OpenMP threads."""
import json
import math
import os
import pathlib

import numpy as np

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


def _log_log(table, x):
    """The value at x of a [[x, y], ...] table (x ascending), interpolated in log-log, held
    beyond its ends."""
    xs, ys = zip(*table)
    return math.exp(np.interp(math.log(x), np.log(xs), np.log(ys)))


def estimated_interactions(grains, bonds, rates):
    return bonds + _log_log(rates["interactions_per_grain"], grains) * grains


def dem_step_s(rates, interactions):
    """The DEM's wall time per step with I interactions: c_dem(I) I."""
    return _log_log(rates["dem_interaction_step_s"], interactions) * interactions


def exchange_s(rates, grains):
    """The DEM side of one exchange: gather, porosity and drag, forces set back."""
    return _log_log(rates["exchange_s"], grains)


def solver_s(rates, cells):
    """The solver's step between two exchanges."""
    return _log_log(rates["solver_step_s"], cells)


def predicted_wall_s(rates, *, steps, grains, bonds, exchanges=0, cells=0):
    """The run's stepping wall time in s (build, packing and settling not included)."""
    per_step = dem_step_s(rates, estimated_interactions(grains, bonds, rates))
    wall = steps * per_step
    if exchanges:
        dem_per_interval = per_step * steps / exchanges
        wall += exchanges * (exchange_s(rates, grains) + max(0.0, solver_s(rates, cells) - dem_per_interval))
    return wall


def describe_cost(steps, grains, bonds, exchanges=0, cells=0, n_threads=None, case=None):
    """'expected about N min (...)', or why no estimate can be given. ``case`` ("<preset>
    <fluid>"): where a whole run of it was checked against its estimate (bench/cost_model.py's
    ``whole_runs``), how far off that estimate was."""
    measured = load_rates()
    n = threads() if n_threads is None else n_threads
    if measured is None or str(n) not in measured["threads"]:
        return f"no cost estimate: no rates measured for {n} thread(s) (/usr/bin/python3 -m bench.cost_model)"
    wall = predicted_wall_s(measured["threads"][str(n)], steps=steps, grains=grains, bonds=bonds,
                            exchanges=exchanges, cells=cells)
    text = (f"expected about {math.ceil(wall / 60)} min on {n} thread(s) at the rates measured on "
            f"{measured['machine']} ({measured['date']}; bare YADE {measured['bare_M_particle_steps_s']:.2g} M "
            f"particle-steps/s there), alone")
    whole = measured["threads"][str(n)].get("whole_runs", {}).get(case)
    if whole:
        text += (f"; a whole `{case}` run alone took {whole['measured_wall_s'] / whole['predicted_wall_s']:.1f}x "
                 f"its estimate there ({whole['measured_wall_s'] / 60:.0f} min, {whole['date']})")
    beside = measured.get("rows_beside", {}).get(str(n))
    if beside:
        text += (f"; whole study rows run two at once took {beside['median']:.1f}x their scene's run alone "
                 f"(median of {beside['n']}, {beside['min']:.1f}-{beside['max']:.1f}x; bench/row_costs.py)")
    return text
