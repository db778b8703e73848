"""Tier 1: sim.cost's wall-time model against the sum written out by hand."""
import math

import pytest

from sim import cost

# each measured at two sizes: the DEM's time per interaction-step at 1,000 and 10,000
# interactions, 3 interactions per grain, an exchange 3 ms with 1,000 grains and 4 ms with
# 2,000, a solver step 6 ms on 1,000 cells and 501 ms on 100,000
RATES = dict(dem_interaction_step_s=[[1_000, 1e-7], [10_000, 4e-7]], interactions_per_grain=[[10, 3.0], [1e5, 3.0]],
             exchange_s=[[1_000, 3e-3], [2_000, 4e-3]], solver_step_s=[[1_000, 6e-3], [100_000, 0.501]])


def test_a_dry_run_costs_its_steps_times_its_interactions_at_the_rate_of_its_size():
    # 1,000 grains, 400 bonds: I = 400 + 3 x 1,000 = 3,400, at log-log interpolated
    # 1e-7 x 4^(log(3.4) / log(10)) per interaction-step
    wall = cost.predicted_wall_s(RATES, steps=10_000, grains=1_000, bonds=400)
    assert wall == pytest.approx(10_000 * 3_400 * 1e-7 * 4 ** math.log10(3.4))


def test_sizes_beyond_the_measured_ones_keep_the_nearest_rate():
    assert cost.dem_step_s(RATES, 100) == pytest.approx(100 * 1e-7)
    assert cost.dem_step_s(RATES, 50_000) == pytest.approx(50_000 * 4e-7)
    assert cost.exchange_s(RATES, 1_414) == pytest.approx(3e-3 * (4 / 3) ** 0.5, rel=1e-3)   # log-log midpoint


def test_a_coupled_run_adds_its_exchanges_and_the_solver_only_where_it_outlasts_the_dem():
    kw = dict(steps=10_000, grains=2_000, bonds=4_000, exchanges=100)
    dem_step = 10_000 * 4e-7                                     # I = 4,000 + 6,000: 4 ms
    exchange = 4e-3
    hidden = cost.predicted_wall_s(RATES, cells=1_000, **kw)     # solver 6 ms < 100 steps x 4 ms
    assert hidden == pytest.approx(10_000 * dem_step + 100 * exchange)
    slow = cost.predicted_wall_s(RATES, cells=100_000, **kw)     # solver 501 ms > 400 ms of DEM
    assert slow == pytest.approx(10_000 * dem_step + 100 * exchange + 100 * (0.501 - 100 * dem_step))


def test_describe_names_the_rates_or_says_none_were_measured(monkeypatch):
    monkeypatch.setattr(cost, "load_rates", lambda path=None: None)
    assert "no cost estimate" in cost.describe_cost(10, 10, 0, n_threads=1)
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5, "threads": {"1": RATES}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(100_000, 100, 100, n_threads=1)     # I = 400: 4 s
    assert "expected about 1 min on 1 thread(s)" in text and "a cpu" in text and "2.5 M" in text
    assert "no rates measured for 2" in cost.describe_cost(100_000, 100, 100, n_threads=2)


def test_describe_quotes_what_rows_two_at_once_took(monkeypatch):
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5, "threads": {"1": RATES},
                "rows_beside": {"1": {"n": 15, "median": 2.63, "min": 0.56, "max": 11.6}}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(100_000, 100, 100, n_threads=1)
    assert "expected about 1 min on 1 thread(s)" in text and text.count("alone") == 2
    assert "took 2.6x" in text and "median of 15, 0.6-11.6x" in text
    measured["threads"]["2"] = RATES                                 # none measured on 2 threads
    assert "two at once" not in cost.describe_cost(100_000, 100, 100, n_threads=2)


def test_describe_quotes_how_far_off_a_whole_run_of_the_same_case_was(monkeypatch):
    whole = {"paper_fast mixture": {"run": "paper_fast_mixture", "measured_wall_s": 3_000.0,
                                    "predicted_wall_s": 1_500.0, "date": "2026-12-21"}}
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5,
                "threads": {"2": dict(RATES, whole_runs=whole)}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(100_000, 100, 100, n_threads=2, case="paper_fast mixture")
    assert "a whole `paper_fast mixture` run alone took 2.0x its estimate there (50 min, 2026-12-21)" in text
    assert "whole" not in cost.describe_cost(100_000, 100, 100, n_threads=2, case="quick dry")
    assert "whole" not in cost.describe_cost(100_000, 100, 100, n_threads=2)
