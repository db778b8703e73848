"""Tier 1: sim.cost's wall-time model against the sum written out by hand."""
import pytest

from sim import cost

# a step costs 0.1 ms, 0.1 us a body, 0.2 us a pair near contact, 0.8 us a real interaction and
# half the solver's time per step; 3 interactions per grain; contacts per grain 0.5 up to 1 s,
# rising to 1 at 2 s and 2 at 3 s; an exchange 3 ms with 1,000 grains and 4 ms with 2,000, a fluid
# step 6 ms on 1,000 cells and 501 ms on 100,000
RATES = dict(dem_step=dict(base_s=1e-4, body_s=1e-7, pair_s=2e-7, real_s=8e-7, solver_share=0.5),
             interactions_per_grain=[[10, 3.0], [1e5, 3.0]],
             contacts_per_grain=[{"grains": 1_000, "time_s": [1.0, 2.0, 3.0], "per_grain": [0.5, 1.0, 2.0]}],
             exchange_s=[[1_000, 3e-3], [2_000, 4e-3]], fluid_step_s=[[1_000, 6e-3], [100_000, 0.501]])


def test_the_contacts_per_grain_are_averaged_over_the_run_and_held_past_the_profile():
    assert cost.mean_contacts_per_grain(RATES, 1_000, 0.5) == pytest.approx(0.5)
    assert cost.mean_contacts_per_grain(RATES, 1_000, 1.5) == pytest.approx((0.5 * 1 + 0.5 * (0.5 + 0.75) / 2) / 1.5)
    whole = 0.5 * 1 + (0.5 + 1.0) / 2 + (1.0 + 2.0) / 2
    assert cost.mean_contacts_per_grain(RATES, 1_000, 3.0) == pytest.approx(whole / 3)
    assert cost.mean_contacts_per_grain(RATES, 1_000, 5.0) == pytest.approx((whole + 2 * 2.0) / 5)


def test_a_dry_run_costs_its_steps_at_its_bodies_pairs_and_real_interactions():
    # 1,000 grains, 400 bonds, 200 nodes, 3 s: I = 400 + 3,000; R = 400 + 1,000 x 2.75 / 3
    real = 400 + 1_000 * 2.75 / 3
    per_step = 1e-4 + 1e-7 * 1_200 + 2e-7 * (3_400 - real) + 8e-7 * real
    wall = cost.predicted_wall_s(RATES, steps=10_000, grains=1_000, bonds=400, nodes=200, end_time_s=3.0)
    assert wall == pytest.approx(10_000 * per_step)


def test_a_coupled_run_adds_its_exchanges_the_solvers_share_and_the_solver_where_it_outlasts_the_dem():
    kw = dict(steps=10_000, grains=1_000, bonds=400, nodes=200, end_time_s=3.0, exchanges=100, fluid_steps=2)
    real = 400 + 1_000 * 2.75 / 3
    dry_step = 1e-4 + 1e-7 * 1_200 + 2e-7 * (3_400 - real) + 8e-7 * real
    solver = 2 * 6e-3                                               # two fluid steps an exchange
    step = dry_step + 0.5 * solver * 100 / 10_000
    hidden = cost.predicted_wall_s(RATES, cells=1_000, **kw)        # 12 ms < 100 steps of the DEM
    assert hidden == pytest.approx(10_000 * step + 100 * 3e-3)
    solver = 2 * 0.501
    step = dry_step + 0.5 * solver * 100 / 10_000
    slow = cost.predicted_wall_s(RATES, cells=100_000, **kw)        # 1 s > 100 steps of the DEM
    assert slow == pytest.approx(10_000 * step + 100 * (3e-3 + solver - 100 * step))


@pytest.mark.parametrize("interval_s, max_delta_t_s, steps", [
    (1e-3, None, 1), (1e-3, 0.01, 1), (9.95e-4, 5.6e-4, 2), (1e-3, 5e-4, 2), (1e-3, 3e-4, 4)])
def test_fluid_steps_per_exchange(interval_s, max_delta_t_s, steps):
    assert cost.fluid_steps_per_exchange(interval_s, max_delta_t_s) == steps


def test_describe_names_the_rates_or_says_none_were_measured(monkeypatch):
    monkeypatch.setattr(cost, "load_rates", lambda path=None: None)
    assert "no cost estimate" in cost.describe_cost(10, 10, 0, 0, 1.0, n_threads=1)
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5, "threads": {"1": RATES}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=1)       # 16.9 s
    assert "expected about 1 min on 1 thread(s)" in text and "a cpu" in text and "2.5 M" in text
    assert "no rates measured for 2" in cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=2)
    measured["threads"]["2"] = {"dem_interaction_step_s": [[1_000, 1e-7]]}      # an older model's rates
    assert "no rates measured for 2" in cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=2)


def test_describe_quotes_what_rows_two_at_once_took(monkeypatch):
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5, "threads": {"1": RATES},
                "rows_beside": {"1": {"n": 15, "median": 2.63, "min": 0.56, "max": 11.6}}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=1)
    assert "expected about 1 min on 1 thread(s)" in text and text.count("alone") == 2
    assert "took 2.6x" in text and "median of 15, 0.6-11.6x" in text
    measured["threads"]["2"] = RATES                                 # none measured on 2 threads
    assert "two at once" not in cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=2)


def test_describe_quotes_how_far_off_a_whole_run_of_the_same_case_was(monkeypatch):
    whole = {"paper_fast mixture": {"run": "paper_fast_mixture", "measured_wall_s": 3_000.0,
                                    "predicted_wall_s": 2_500.0, "date": "2026-12-21"}}
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5,
                "threads": {"2": dict(RATES, whole_runs=whole)}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=2, case="paper_fast mixture")
    assert "a whole `paper_fast mixture` run alone took 1.20x its estimate there (50 min, 2026-12-21)" in text
    assert "whole" not in cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=2, case="quick dry")
    assert "whole" not in cost.describe_cost(10_000, 1_000, 400, 200, 3.0, n_threads=2)


def test_the_fit_recovers_the_coefficients_its_report_intervals_were_made_with():
    from bench import cost_model
    true = dict(base_s=1e-5, body_s=5e-8, pair_s=4e-8, real_s=2e-7, solver_share=0.3)
    sizes = {"test_dry": (127, 1.0), "test_mixture": (128, 2.0), "reference_mixture": (252, 2.2),
             "study_mixture": (843, 3.0), "design_mixture_1.5s": (6748, 1.5)}
    records = []
    for k, (name, (grains, end_s)) in enumerate(sizes.items()):
        segments = []
        for j in range(6):          # contacts rising into the deposit, a solver beside some of it
            bodies, inter = (1.6 - 0.1 * j) * grains, (4 + 0.3 * (j * 7 % 5)) * grains     # grains leave
            real, solver = (1 + j) * 0.4 * grains, 1e-4 * (j % 3) * k
            per_step = (true["base_s"] + true["body_s"] * bodies + true["pair_s"] * (inter - real)
                        + true["real_s"] * real + true["solver_share"] * solver)
            segments.append(dict(steps=1000.0, dem_wall_s=1000 * per_step, solver_s=1000 * solver, bodies=bodies,
                                 interactions=inter, real_interactions=real))
        records.append(dict(name=name, grains=grains, bonds=grains, mean_interactions=4.5 * grains, exchanges=10,
                            coupling_s=0.01 * grains, solver_s=0.5, cells=grains, fluid_steps_per_exchange=2,
                            segments=segments, contacts_profile={"grains": grains, "time_s": [0.0, end_s],
                                                                 "per_grain": [0.0, end_s]}))
    rates = cost_model.fit(records, profile_files=())
    assert rates["dem_step"] == pytest.approx(true, rel=1e-6)
    # 127 and 128 grains are one size: its longer profile (2 s) stands for it
    assert [(p["grains"], p["time_s"][-1]) for p in rates["contacts_per_grain"]] == [
        (128, 2.0), (252, 2.2), (843, 3.0), (6748, 1.5)]
    assert rates["fluid_step_s"][0][1] == pytest.approx(0.5 / 10 / 2)      # a fluid step, two an exchange
