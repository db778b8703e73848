"""Tier 1: sim.cost's wall-time model against the sum written out by hand."""
import math

import pytest

from sim import cost

# at 1,000 grains a step costs 0.1 ms, 0.2 us a pair near contact and 0.8 us a real
# interaction (at 10,000 grains: 0.3 ms, 0.2 us and 1.6 us), 50 us per body and second of step
# (the collider) and half the solver's time per step (1.5x at 10,000); 3 interactions per grain; contacts per
# grain 0.5 up to 1 s, rising to 1 at 2 s and 2 at 3 s; an exchange 3 ms with 1,000 grains and
# 4 ms with 2,000, a fluid step 6 ms on 1,000 cells and 501 ms on 100,000
RATES = dict(dem_step=[dict(grains=1_000, base_s=1e-4, pair_s=2e-7, real_s=8e-7, solver_share=0.5),
                       dict(grains=10_000, base_s=3e-4, pair_s=2e-7, real_s=1.6e-6, solver_share=1.5)],
             moved_s_per_s=50e-6, interactions_per_grain=[[10, 3.0], [1e5, 3.0]],
             contacts_per_grain=[{"grains": 1_000, "time_s": [1.0, 2.0, 3.0], "per_grain": [0.5, 1.0, 2.0]}],
             exchange_s=[[1_000, 3e-3], [2_000, 4e-3]], fluid_step_s=[[1_000, 6e-3], [100_000, 0.501]])
KW = dict(steps=10_000, grains=1_000, bonds=400, nodes=200, end_time_s=3.0)      # dt 0.3 ms
REAL = 400 + 1_000 * 2.75 / 3                     # the contacts' mean along the profile, 0 to 3 s
DRY_STEP = 1e-4 + 2e-7 * (3_400 - REAL) + 8e-7 * REAL + 50e-6 * 1_200 * 3e-4


def test_the_contacts_per_grain_are_averaged_over_the_run_and_held_past_the_profile():
    assert cost.mean_contacts_per_grain(RATES, 1_000, 0.5) == pytest.approx(0.5)
    assert cost.mean_contacts_per_grain(RATES, 1_000, 1.5) == pytest.approx((0.5 * 1 + 0.5 * (0.5 + 0.75) / 2) / 1.5)
    whole = 0.5 * 1 + (0.5 + 1.0) / 2 + (1.0 + 2.0) / 2
    assert cost.mean_contacts_per_grain(RATES, 1_000, 3.0) == pytest.approx(whole / 3)
    assert cost.mean_contacts_per_grain(RATES, 1_000, 5.0) == pytest.approx((whole + 2 * 2.0) / 5)


def test_a_dry_run_costs_its_steps_at_its_pairs_real_interactions_and_moves():
    assert cost.predicted_wall_s(RATES, **KW) == pytest.approx(10_000 * DRY_STEP)


def test_the_coefficients_go_linearly_in_log_grains_between_the_sizes_and_are_held_beyond():
    mid = 10 ** 3.5          # halfway in log G: base 0.2 ms, real 1.2 us, the solver's share 1.0
    assert cost.dem_step_s(RATES, mid, 1_000, 1_000, 0, 0.0, 1e-4) == pytest.approx(2e-4 + 1.2e-6 * 1_000 + 1e-4)
    assert cost.dem_step_s(RATES, 100, 1_000, 1_000, 0, 0.0, 1e-4) == pytest.approx(1e-4 + 8e-7 * 1_000 + 0.5e-4)
    assert cost.dem_step_s(RATES, 1e5, 1_000, 1_000, 0, 0.0, 1e-4) == pytest.approx(3e-4 + 1.6e-6 * 1_000 + 1.5e-4)


def test_a_coupled_run_adds_its_exchanges_the_solvers_share_and_the_solver_where_it_outlasts_the_dem():
    kw = dict(KW, exchanges=100, fluid_steps=2)
    solver = 2 * 6e-3                                               # two fluid steps an exchange
    step = DRY_STEP + 0.5 * solver * 100 / 10_000
    hidden = cost.predicted_wall_s(RATES, cells=1_000, **kw)        # 12 ms < 100 steps of the DEM
    assert hidden == pytest.approx(10_000 * step + 100 * 3e-3)
    solver = 2 * 0.501
    step = DRY_STEP + 0.5 * solver * 100 / 10_000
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
    one_share = [{k: v for k, v in size.items() if k != "solver_share"} for size in RATES["dem_step"]]
    measured["threads"]["2"] = dict(RATES, dem_step=one_share, solver_share=0.5)      # the one-share model's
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


FIT_SIZES = {127: dict(base_s=2e-5, pair_s=1e-8, real_s=1e-7), 252: dict(base_s=3e-5, pair_s=2e-8, real_s=2e-7),
             843: dict(base_s=4e-5, pair_s=3e-8, real_s=2.5e-7), 6748: dict(base_s=1e-4, pair_s=4e-8, real_s=5e-7)}
FIT_MOVED = 2e-3
# the solver's share where a size was run dry and coupled; at 252 grains linear in log G between
FIT_SHARES = {127: 1.7, 843: 0.2, 6748: 0.4}
FIT_SHARES[252] = 1.7 + (0.2 - 1.7) * math.log(252 / 127) / math.log(843 / 127)


def calibration_records(slower=None):
    """Calibration records made with FIT_SIZES, FIT_MOVED and FIT_SHARES; ``slower``: {name:
    factor} runs whose every time is that factor longer."""
    from bench import cost_model
    runs = {"test_dry": (127, 1.0, 1e-5, 0), "test_mixture": (128, 2.0, 1e-5, 1), "reference_mixture": (252, 2.2, 1e-5, 1),
            "study_dry": (843, 3.0, 2.5e-5, 0), "study_mixture": (843, 3.0, 2.5e-5, 1),
            "design_dry_1.5s": (6748, 1.5, 2.5e-5, 0), "design_mixture_1.5s": (6748, 1.5, 2.5e-5, 1),
            "paper_fast_mixture": (6748, 7.5, 6e-5, 1)}
    assert set(runs) == set(cost_model.CALIBRATION)
    records = []
    for name, (grains, end_s, dt_s, coupled) in runs.items():
        size = 127 if grains == 128 else grains
        c, share = FIT_SIZES[size], FIT_SHARES[size]
        f = (slower or {}).get(name, 1.0)
        segments = []
        for j in range(6):          # grains leaving, contacts rising into the deposit, a solver beside
            bodies, inter = (1.6 - 0.1 * j) * grains, (4 + 0.3 * (j * 7 % 5)) * grains
            real, solver = (1 + j) * 0.4 * grains, coupled * 1e-4 * (1 + j % 3)
            per_step = (c["base_s"] + c["pair_s"] * (inter - real) + c["real_s"] * real + FIT_MOVED * bodies * dt_s
                        + share * solver)
            segments.append(dict(steps=1000.0, dem_wall_s=f * 1000 * per_step, solver_s=f * 1000 * solver,
                                 bodies=bodies, interactions=inter, real_interactions=real))
        records.append(dict(name=name, grains=grains, bonds=grains, mean_interactions=4.5 * grains, dt_s=dt_s,
                            exchanges=10 * coupled, coupling_s=f * 0.01 * grains, solver_s=f * 0.5, cells=grains,
                            fluid_steps_per_exchange=2, segments=segments,
                            contacts_profile={"grains": grains, "time_s": [0.0, end_s], "per_grain": [0.0, end_s]}))
    return records


def assert_fit_recovers(rates):
    assert rates["moved_s_per_s"] == pytest.approx(FIT_MOVED, rel=1e-6)
    for got, (grains, want) in zip(rates["dem_step"], FIT_SIZES.items()):
        assert got == pytest.approx(dict(grains=grains, solver_share=FIT_SHARES[grains], **want), rel=1e-6)


def test_the_fit_recovers_the_coefficients_its_report_intervals_were_made_with():
    from bench import cost_model
    rates = cost_model.fit(calibration_records())
    assert_fit_recovers(rates)
    # 127 and 128 grains are one size, as are the two 6,748-grain runs: the longer profile stands for it
    assert [(p["grains"], p["time_s"][-1]) for p in rates["contacts_per_grain"]] == [
        (128, 2.0), (252, 2.2), (843, 3.0), (6748, 7.5)]
    assert rates["fluid_step_s"][0][1] == pytest.approx(0.5 / 10 / 2)      # a fluid step, two an exchange


def test_a_calibration_run_on_a_slower_host_is_fitted_at_the_calibrations_bare_rate():
    """The whole paper_fast run took 1.5x as long on a host running bare YADE at 2 M against
    the calibration's 3 M: scaled by its bracket, the fit is the one of the runs at 3 M; as
    measured it is not (its size's coefficients come out 1.5x off)."""
    from bench import cost_model
    records = calibration_records(slower={"paper_fast_mixture": 1.5})
    records[-1].update(bare_M_before=[1.9, 2.0], bare_M_after=[2.0, 2.1])
    assert_fit_recovers(cost_model.fit([cost_model.at_bare_M(r, 3.0) for r in records]))
    with pytest.raises(AssertionError):
        assert_fit_recovers(cost_model.fit(records))
    assert cost_model.at_bare_M(records[0], 3.0) is records[0]      # no bracket: as measured


def test_the_check_scales_a_prediction_by_the_calibration_hosts_bare_rate_over_the_runs():
    """A dry run that took twice its prediction on a host running bare YADE at half the
    calibration's rate (2 M beside it, 4 M at the calibration) is off by -50 % raw and 0 %
    scaled; a record without the bracket gets no scaled error."""
    from bench import cost_model
    predicted = 10_000 * DRY_STEP
    rec = dict(name="quick_dry", wall_s=2 * predicted, reported_steps=10_000, dem_wall_s=2 * predicted,
               mean_interactions=3_400, mean_real_interactions=REAL, exchanges=0, cells=0,
               bare_M_before=[1.9, 2.0], bare_M_after=[2.0, 2.1], **KW)
    old = {k: v for k, v in rec.items() if not k.startswith("bare_M")}
    got = cost_model.check([rec, dict(old, name="study_mixture")], RATES, bare_M=4.0)
    assert got["quick_dry"]["error"] == pytest.approx(-0.5)
    assert got["quick_dry"]["host_factor"] == pytest.approx(4.0 / 2.0)
    assert got["quick_dry"]["host_scaled_error"] == pytest.approx(0.0, abs=1e-12)
    assert got["study_mixture"]["host_scaled_error"] is None


def test_each_report_interval_is_checked_at_its_own_state():
    """Two intervals of a dry run at the same state (1,200 bodies, 3,400 interactions, 1,000
    real): one took the model's time (0.1 ms + 0.2 us x 2,400 + 0.8 us x 1,000 + 50 us x 1,200 x
    0.3 ms = 1.398 ms a step), one twice it (a host episode); a third at 2,000 real ones took
    its own prediction (0.1 + 0.2 x 1,400 + 0.8 x 2,000 + 18 us = 1.998 ms): ratios 1, 2 and 1."""
    from bench import cost_model
    seg = dict(steps=100.0, solver_s=0.0, bodies=1_200, interactions=3_400, real_interactions=1_000)
    rec = dict(grains=1_000, dt_s=3e-4, segments=[dict(seg, dem_wall_s=0.1398), dict(seg, dem_wall_s=0.2796),
                                                  dict(seg, real_interactions=2_000, dem_wall_s=0.1998)])
    assert cost_model.interval_ratios(RATES, rec) == pytest.approx([1.0, 2.0, 1.0])
    assert cost_model.interval_ratios(RATES, dict(rec, segments=[])) == []
