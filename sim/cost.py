"""What a run will cost in wall time, from rates measured on a machine (bench/cost_model.py
writes them to ``sim/cost_rates.json``):

    wall  = steps t_dem + exchanges (t_exchange(G) + max(0, n_f t_fluid(C) - t_dem steps / exchanges))
    t_dem = t_0(G) + c_pair(G) (I - R) + c_real(G) R + c_move N dt + k n_f t_fluid(C) exchanges / steps

I interactions the collider keeps, R of them real (bonds and contacts), G grains, N bodies
(grains and nodes), dt the step (the collider sorts more often per step the farther a body
moves in one), n_f fluid
steps per exchange, t_fluid(C) a fluid step on C cells. A real interaction runs the contact law,
a pair near contact only its geometry test, so the two are priced apart: the debris piled
behind the net holds several times the contacts of the flow (series/cost of any run). The
coefficients are fitted per scene size on the report intervals of a whole calibration run of
that size, flow and deposit alike, and interpolated between sizes in log G, held beyond: per
real interaction a step costs more in a larger scene (the caches hold less of it), and t_0
carries the bodies and the engines' fixed cost. c_move is fitted on a scene size run at two
steps, k, what the solver beside the DEM takes from it (the cores they share), on a dry and a
mixture run of one scene. The solver runs
beside the DEM between exchanges and adds to the wall time only where its steps outlast the
DEM's interval. t_exchange(G) and t_fluid(C) are measured at a few sizes and interpolated in
log-log, held beyond the ends. I and R are estimated from the scene: I = bonds + n_I(G) G, with
the interactions per grain n_I(G) measured and interpolated the same way, and R = bonds + G r,
r the contacts per grain averaged over the run's simulated time along r(t) measured on the
whole calibration run of the nearest size (held past its end). Rates per thread count; a run is
predicted with the rates of its OpenMP threads."""
import json
import math
import pathlib

import numpy as np

from base.host import threads

RATES_PATH = pathlib.Path(__file__).with_name("cost_rates.json")


def load_rates(path=RATES_PATH):
    """The measured rates ({threads: {...}}, "machine", "date"), or None if none were measured."""
    try:
        return json.loads(pathlib.Path(path).read_text())
    except FileNotFoundError:
        return None


def _log_log(table, x):
    """The value at x of a [[x, y], ...] table (x ascending), interpolated in log-log, held
    beyond its ends."""
    xs, ys = zip(*table)
    return math.exp(np.interp(math.log(x), np.log(xs), np.log(ys)))


def estimated_interactions(grains, bonds, rates):
    return bonds + _log_log(rates["interactions_per_grain"], grains) * grains


def mean_contacts_per_grain(rates, grains, end_time_s):
    """r(t) of the measured whole run nearest in grains, averaged over [0, end_time_s]."""
    prof = min(rates["contacts_per_grain"], key=lambda p: abs(math.log(p["grains"] / grains)))
    t, r = np.asarray(prof["time_s"], float), np.asarray(prof["per_grain"], float)
    if end_time_s <= t[0]:
        return float(r[0])
    inside = t < end_time_s
    ts = np.append(t[inside], end_time_s)
    rs = np.append(r[inside], np.interp(end_time_s, t, r))
    area = np.trapz(rs, ts) + r[0] * t[0]       # r held at its first value before the first report
    return float(area / end_time_s)


def estimated_real_interactions(grains, bonds, end_time_s, rates):
    return bonds + mean_contacts_per_grain(rates, grains, end_time_s) * grains


def dem_step_s(rates, grains, interactions, real, bodies, dt_s, solver_s_per_step=0.0):
    """The DEM's wall time per step: t_0 + c_pair (I - R) + c_real R plus k x the solver's time
    per DEM step at the coefficients of ``grains`` (linear in log G between the calibrated
    sizes), plus c_move N dt."""
    sizes = rates["dem_step"]
    at = lambda key: float(np.interp(math.log(grains), [math.log(c["grains"]) for c in sizes],  # noqa: E731
                                     [c[key] for c in sizes]))
    return (at("base_s") + at("pair_s") * max(0.0, interactions - real) + at("real_s") * real
            + rates["moved_s_per_s"] * bodies * dt_s + at("solver_share") * solver_s_per_step)


def exchange_s(rates, grains):
    """The DEM side of one exchange: gather, porosity and drag, forces set back."""
    return _log_log(rates["exchange_s"], grains)


def fluid_step_s(rates, cells):
    """One step of the solver."""
    return _log_log(rates["fluid_step_s"], cells)


def fluid_steps_per_exchange(interval_s, fluid_max_delta_t_s):
    """The solver's steps between two exchanges: its longest step (maxDeltaT) within the
    exchange interval; one where the step may span the whole interval."""
    if not fluid_max_delta_t_s or fluid_max_delta_t_s >= interval_s:
        return 1
    return math.ceil(interval_s / fluid_max_delta_t_s - 1e-9)


def predicted_step(rates, *, steps, grains, bonds, nodes, end_time_s, exchanges=0, cells=0, fluid_steps=1):
    """(I, R, the solver's time per exchange, the DEM's time per step) of a run predicted from
    its scene; ``fluid_steps`` the solver's steps per exchange."""
    inter = estimated_interactions(grains, bonds, rates)
    real = min(inter, estimated_real_interactions(grains, bonds, end_time_s, rates))
    solver = fluid_steps * fluid_step_s(rates, cells) if exchanges else 0.0
    per_step = dem_step_s(rates, grains, inter, real, grains + nodes, end_time_s / steps, solver * exchanges / steps)
    return inter, real, solver, per_step


def predicted_wall_s(rates, *, steps, grains, exchanges=0, **scene):
    """The run's stepping wall time in s (build, packing and settling not included); ``scene``
    as predicted_step takes it."""
    _, _, solver, per_step = predicted_step(rates, steps=steps, grains=grains, exchanges=exchanges, **scene)
    wall = steps * per_step
    if exchanges:
        wall += exchanges * (exchange_s(rates, grains) + max(0.0, solver - per_step * steps / exchanges))
    return wall


def describe_cost(steps, grains, bonds, nodes, end_time_s, exchanges=0, cells=0, fluid_steps=1, n_threads=None,
                  case=None):
    """'expected about N min (...)', or why no estimate can be given. ``case`` ("<preset>
    <fluid>"): where a whole run of it was checked against its estimate (bench/cost_model.py's
    ``whole_runs``), how far off that estimate was."""
    measured = load_rates()
    n = threads() if n_threads is None else n_threads
    mine = measured["threads"].get(str(n), {}) if measured else {}
    if not all("solver_share" in size for size in mine.get("dem_step", [{}])):     # none, or an older model's
        return f"no cost estimate: no rates measured for {n} thread(s) (/usr/bin/python3 -m bench.cost_model)"
    wall = predicted_wall_s(mine, steps=steps, grains=grains, bonds=bonds, nodes=nodes,
                            end_time_s=end_time_s, exchanges=exchanges, cells=cells, fluid_steps=fluid_steps)
    text = (f"expected about {math.ceil(wall / 60)} min on {n} thread(s) at the rates measured on "
            f"{measured['machine']} ({measured['date']}; bare YADE {measured['bare_M_particle_steps_s']:.2g} M "
            f"particle-steps/s there), alone")
    whole = measured["threads"][str(n)].get("whole_runs", {}).get(case)
    if whole:
        text += (f"; a whole `{case}` run alone took {whole['measured_wall_s'] / whole['predicted_wall_s']:.2f}x "
                 f"its estimate there ({whole['measured_wall_s'] / 60:.0f} min, {whole['date']})")
    beside = measured.get("rows_beside", {}).get(str(n))
    if beside:
        text += (f"; whole study rows run two at once took {beside['median']:.1f}x their scene's run alone "
                 f"(median of {beside['n']}, {beside['min']:.1f}-{beside['max']:.1f}x; bench/row_costs.py)")
    return text
