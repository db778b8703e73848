"""Tier 1: sim.cost's wall-time model against the sum written out by hand."""
import pytest

from sim import cost

RATES = dict(body_step_s=2e-7, interaction_step_s=1e-7, interactions_per_grain=3.0,
             exchange_s=2e-3, exchange_grain_s=1e-6, solver_s=1e-3, solver_cell_s=5e-6)


def test_a_dry_run_costs_its_steps_times_bodies_and_interactions():
    # 1,000 grains + 200 nodes, 400 bonds: I = 400 + 3 x 1,000 = 3,400
    wall = cost.predicted_wall_s(RATES, steps=10_000, bodies=1_200, grains=1_000, bonds=400)
    assert wall == pytest.approx(10_000 * (1_200 * 2e-7 + 3_400 * 1e-7))


def test_a_coupled_run_adds_its_exchanges_and_the_solver_only_where_it_outlasts_the_dem():
    kw = dict(steps=10_000, bodies=1_200, grains=1_000, bonds=400, exchanges=100)
    dem_step = 1_200 * 2e-7 + 3_400 * 1e-7                       # 5.8e-4 s
    exchange = 2e-3 + 1_000 * 1e-6                               # 3 ms
    hidden = cost.predicted_wall_s(RATES, cells=1_000, **kw)     # solver 6 ms < 100 steps x 0.58 ms
    assert hidden == pytest.approx(10_000 * dem_step + 100 * exchange)
    slow = cost.predicted_wall_s(RATES, cells=20_000, **kw)      # solver 101 ms > 58 ms of DEM
    assert slow == pytest.approx(10_000 * dem_step + 100 * exchange + 100 * (0.101 - 100 * dem_step))


def test_describe_names_the_rates_or_says_none_were_measured(monkeypatch):
    monkeypatch.setattr(cost, "load_rates", lambda path=None: None)
    assert "no cost estimate" in cost.describe_cost(10, 10, 10, 0, n_threads=1)
    measured = {"machine": "a cpu", "date": "2026-12-21", "bare_M_particle_steps_s": 2.5, "threads": {"1": RATES}}
    monkeypatch.setattr(cost, "load_rates", lambda path=None: measured)
    text = cost.describe_cost(100_000, 1_200, 1_000, 400, n_threads=1)
    assert "expected about 1 min on 1 thread(s)" in text and "a cpu" in text and "2.5 M" in text
    assert "no rates measured for 2" in cost.describe_cost(100_000, 1_200, 1_000, 400, n_threads=2)
