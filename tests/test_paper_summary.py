"""The paper comparison (studies.paper_summary): the drag regime table against closed forms,
the peak-force steps against the scatter, the README block, and a run over the committed files."""
import math
import os

import pytest

from studies import paper_summary as P


@pytest.mark.parametrize("re_p", [1e3, 1e4, 1e5])
def test_lone_grain_drag_coefficients(re_p):
    # Koch-Hill alone: F = F0 + F3 Re/2 with F0(0) = 1, F3(0) = 0.0673 + 0.0232; Cd = 24 F / Re
    assert P.drag_cd("koch_hill", 0.0, re_p) == pytest.approx(24 * (1 + (0.0673 + 0.0232) * re_p / 2) / re_p, rel=1e-6)
    # Di Felice's single-sphere Cd = (0.63 + 4.8 / sqrt(Re))^2
    assert P.drag_cd("di_felice", 0.0, re_p) == pytest.approx((0.63 + 4.8 / math.sqrt(re_p)) ** 2, rel=1e-6)
    assert P.drag_cd("koch_hill_eq9_model_a", 0.0, re_p) == pytest.approx(P.drag_cd("koch_hill", 0.0, re_p), rel=1e-6)


def test_eq9_is_koch_hill_times_eps_f():
    for eps_p in (0.2373, 0.4983):
        assert P.drag_cd("koch_hill_eq9_model_a", eps_p, 1e4) == pytest.approx(
            (1 - eps_p) * P.drag_cd("koch_hill", eps_p, 1e4), rel=1e-9)


def _run(**p_and_peak):
    peak = p_and_peak.pop("peak")
    return {"p": p_and_peak, "m": {"peak_impact_N": peak}}


def test_peak_steps_against_the_spread():
    done = [_run(slope_deg=20.0, peak=100.0), _run(slope_deg=30.0, peak=150.0), _run(slope_deg=25.0, peak=110.0)]
    steps = P.peak_steps("Peak impact force grows with slope angle (20-35 deg)", done)
    assert [lab for lab, _ in steps] == ["20->25 deg", "25->30 deg"]
    assert steps[0][1] == pytest.approx(10 / 105) and steps[1][1] == pytest.approx(40 / 130)
    note = P.scatter_note("Peak impact force grows with slope angle (20-35 deg)", done, {"peak_impact_N": 0.2})
    assert "1 of 2 within the scatter" in note
    assert "all beyond" in P.scatter_note("Peak impact force grows with slope angle", done, {"peak_impact_N": 0.05})
    pairs = [_run(solid_fraction=0.2373, fluid="mixture", peak=120.0), _run(solid_fraction=0.2373, fluid="dry", peak=80.0),
             _run(solid_fraction=0.4983, fluid="dry", peak=80.0)]
    steps = P.peak_steps("A mixture's peak force exceeds its dry twin's", pairs)
    assert steps == [("23.73 %", pytest.approx(0.4))]
    assert P.peak_steps("Stationary impact force grows with slope angle", done) is None


def test_level_off_change_above_the_threshold_against_the_spread():
    def run(phi, fluid, peak, f_t, retained):
        return {"p": {"solid_fraction": phi, "fluid": fluid},
                "m": {"peak_impact_N": peak, "F_T_N": f_t, "retained_fraction": retained}}
    done = [run(0.2373, "mixture", 150.0, 100.0, 0.2), run(0.4983, "mixture", 320.0, 200.0, 0.4),
            run(0.6041, "mixture", 372.0, 240.0, 0.5), run(0.6041, "dry", 10.0, 240.0, 0.9)]
    text = "Normalised peak force (mixture) grows with solid fraction up to ~55 %, then levels off"
    label, change, key = P.level_change(text, done)
    # 1.6 at the pivot (49.83 %), 1.55 at 60.41 %: (1.55 - 1.6) / 1.575
    assert label == "49.83 -> 60.41 %" and key == "peak_impact_N" and change == pytest.approx(-0.05 / 1.575)
    assert "within the scatter" in P.scatter_note(text, done, {"peak_impact_N": 0.04})
    assert "beyond the scatter" in P.scatter_note(text, done, {"peak_impact_N": 0.03})
    retained = "Retained mass (mixture) grows with solid fraction up to ~55 %, then levels off"
    assert P.level_change(retained, done)[1:] == (pytest.approx(0.1 / 0.45), "retained_fraction")
    # the dry runs have none at or below the threshold: nothing to compare
    assert P.level_change("Retained mass (dry) grows with solid fraction up to ~55 %, then levels off", done) is None
    assert P.level_change("Peak impact force grows with slope angle", done) is None


def test_readme_block_is_replaced_between_its_marks(tmp_path, monkeypatch):
    start, end = P.README_MARKS
    path = tmp_path / "README.md"
    path.write_text(f"# head\n{start}\nold table\n{end}\ntail\n")
    monkeypatch.setattr(P, "readme_rows", lambda: ["| a |", "|---|", "| new |"])
    P.update_readme(str(path))
    assert path.read_text() == f"# head\n{start}\n| a |\n|---|\n| new |\n{end}\ntail\n"
    path.write_text("no marks\n")
    with pytest.raises(ValueError):
        P.update_readme(str(path))


def test_summary_from_the_committed_files(tmp_path):
    path, written = P.summarize_paper(str(tmp_path))
    md = open(path).read()
    for study in P.COMPARED:
        assert f"| `{study}` |" in md
    assert "| I | single wire | 2,305 | 2,305 |" in md          # Table 3, from the builder
    assert all(os.path.isfile(p) for p in written)


def test_top_edge_sag_and_passed_mass():
    import numpy as np
    rows = np.repeat([0, 1, 2], 3)
    p0 = np.column_stack([np.zeros(9), rows * 0.5, np.tile([0.0, 0.6, 1.2], 3)])
    p = p0.copy()
    p[rows == 2, 1] = [1.0, 0.7, 1.0]                     # the top row's middle node sags to 0.7 m
    run = {"final": {"node_row": rows, "node_positions_m": p, "node_initial_positions_m": p0},
           "debris": {"passed_mass_kg": np.array([0.0, 10.0, 25.0])}}
    assert P.lowest_top_over_installed(run) == pytest.approx(0.7)
    assert P.passed_fraction(run, {"initial_mass_kg": 100.0}) == pytest.approx(0.25)


def _strength_run(strength_mpa, broken, utilisation, preset="design"):
    return {"p": {"bond_strength_Pa": strength_mpa * 1e6, "preset": preset},
            "m": {"broken_bonds": broken, "max_utilisation": utilisation}}


def test_utilisation_ratios_only_where_neither_broke():
    full = {s * 1e6: _strength_run(s, b, u) for s, b, u in ((13, 51, 1.0), (16, 0, 0.8), (19, 0, 0.5))}
    half = {s * 1e6: _strength_run(s, b, u) for s, b, u in ((13, 0, 0.9), (16, 0, 0.6), (25, 0, 0.3))}
    assert P.utilisation_ratios(full, half) == [(16e6, pytest.approx(0.75))]


def test_paper_scale_stand_in_only_while_paper_table_has_no_run(monkeypatch):
    tables = {"paper.table": [], "design.table": [_strength_run(13, 51, 1.0)]}
    monkeypatch.setattr(P, "rows_of", lambda study, table: (["row"], list(tables[table]), []))
    rows, done, note = P.paper_scale_rows("failure_strength")
    assert len(done) == 1 and "design.table" in note
    tables["paper.table"] = [_strength_run(13, 0, 0.9, "paper_fast")]
    rows, done, note = P.paper_scale_rows("failure_strength")
    assert done[0]["p"]["preset"] == "paper_fast" and note == ""
    rows, done, note = P.paper_scale_rows("group1_slope")    # no stand-in named for it
    assert note == ""


def test_drag_advice_numbers_from_closed_forms():
    # lone grain at Re 1e5: Koch-Hill 24/Re + 12 (0.0673 + 0.0232), Di Felice (0.63 + 4.8/sqrt(Re))^2
    ratio = (24 / 1e5 + 12 * (0.0673 + 0.0232)) / (0.63 + 4.8 / math.sqrt(1e5)) ** 2
    text = P.drag_advice({"koch_hill"})
    assert f"{ratio:.1f} times the drag of a sphere" in text and "not all have run" in text
    assert "The runs above" in P.drag_advice(set(P.DRAG_LAWS_COMPARED))


def test_cell_says_why_a_claim_has_no_verdict():
    assert P.cell(None, [], 0, {}) == "not run at this scale"
    assert P.cell(None, [], 6, {}) == "not run yet (0 of 6 rows)"
    assert P.cell(None, [{"p": {}, "m": {}}], 6, {}) == "not told by these runs (1 of 6 rows)"


def test_drag_effects_against_koch_hill_and_the_spread():
    """Each law's change against the Koch-Hill run, forces judged against the twins' spread."""
    m = lambda peak, stat, ret, held: dict(peak_impact_N=peak, stationary_impact_N=stat,  # noqa: E731
                                           retained_fraction=ret, held_fraction=held)
    runs = [("koch_hill", {"m": m(20000.0, 18000.0, 0.40, 0.70)}),
            ("di_felice", {"m": m(15000.0, 17100.0, 0.42, 0.63)})]
    lines = P.drag_effects(runs, {"peak_impact_N": 0.10, "stationary_impact_N": 0.10})
    assert len(lines) == 1 and lines[0].startswith("- di_felice against koch_hill")
    assert "peak force -25.0 % (beyond the twins' spread 10 %)" in lines[0]
    assert "stationary force -5.0 % (within the twins' spread 10 %)" in lines[0]
    assert "retained (SPEC) +2.0 points" in lines[0] and "held by the net -7.0 points" in lines[0]
    assert P.drag_effects(runs[1:], {}) == []       # nothing to compare with


def test_a_shared_row_joins_the_study_at_the_paper_scale(monkeypatch):
    """group2's mixture at 49.83 % is group1's 35 deg row: it counts among group2's rows."""
    g1 = {"desc": "g1p_theta35", "p": {"fluid": "mixture", "solid_fraction": 0.4983}, "m": {}}
    g2 = {"desc": "g2p_dry_phi0.4983", "p": {"fluid": "dry", "solid_fraction": 0.4983}, "m": {}}
    tables = {("group1_slope", "paper.table"): ([(9, "g1p_theta35", {}, "a"), (10, "g1p_theta20", {}, "b")],
                                                [g1, dict(g1, desc="g1p_theta20")]),
              ("group2_solid_fraction", "paper.table"): ([(11, "g2p_dry_phi0.4983", {}, "c")], [g2])}
    monkeypatch.setattr(P, "rows_of", lambda study, table: (*tables[(study, table)], []))
    rows, done, note = P.paper_scale_rows("group2_solid_fraction")
    assert [r[1] for r in rows] == ["g2p_dry_phi0.4983", "g1p_theta35"]
    assert [r["desc"] for r in done] == ["g2p_dry_phi0.4983", "g1p_theta35"] and note == ""


def test_the_shared_row_has_the_parameters_of_the_rows_it_joins():
    """group1's 35 deg paper-scale row stands for group2's mixture at 49.83 %: it must exist
    with group2's slope, barrier, preset and fluid and that solid fraction."""
    from studies import runs as R
    g2 = R.study_rows(os.path.join(P.STUDIES_DIR, "group2_solid_fraction"),
                      os.path.join(P.STUDIES_DIR, "group2_solid_fraction", "paper.table"))
    for other, table, desc in P.PAPER_SHARED_ROWS["group2_solid_fraction"]:
        rows = R.study_rows(os.path.join(P.STUDIES_DIR, other), os.path.join(P.STUDIES_DIR, other, table))
        (shared,) = [p for _, d, p, _ in rows if d == desc]
        assert shared["fluid"] == "mixture" and shared["solid_fraction"] == pytest.approx(0.4983)
        for key in ("preset", "slope_deg", "barrier_type", "checkpoint_interval_s"):
            assert {p[key] for _, _, p, _ in g2} == {shared[key]}, key
        assert not any(p["fluid"] == "mixture" and p["solid_fraction"] == shared["solid_fraction"] for _, _, p, _ in g2)


def test_each_scale_judges_its_steps_against_the_twins_of_its_own_size(monkeypatch):
    """Paper-scale twins, once all step twins ran, for the paper's geometry only, with the other
    packings that ran; the study preset keeps the reduced-scale twins' spread; until then both
    columns use the reduced-scale one."""
    measures = [k for k, _ in P.MEASURES]
    run = lambda desc, peak: {"desc": desc, "m": {k: (peak if k == "peak_impact_N" else 1.0) for k in measures}}  # noqa: E731
    twins = [run("tw_a", 98.0), run("tw_b", 102.0)]
    tables = {("paper_twins", "params.table"): (["a", "b"], twins),
              ("paper_twins", "seeds.table"): (["s1", "s2"], []),
              ("group1_slope", "paper.table"): (["g1"], [run(P.PAPER_TWINS[3], 100.0)])}
    monkeypatch.setattr(P, "rows_of", lambda study, table: (*tables[(study, table)], []))
    monkeypatch.setattr(P, "_reduced_scale_spreads", lambda: ({"peak_impact_N": 0.45}, "reference_scale:4"))
    got = P.twin_spreads()
    assert got["paper"][0]["peak_impact_N"] == pytest.approx(4.0 / 100.0) and got["paper"][1] == "paper_scale:3:0"
    assert got["study"] == ({"peak_impact_N": 0.45}, "reference_scale:4")
    tables[("paper_twins", "seeds.table")] = (["s1", "s2"], [run("seed_1", 110.0)])   # another packing ran
    got = P.twin_spreads()
    assert got["paper"][0]["peak_impact_N"] == pytest.approx(12.0 / 102.5) and got["paper"][1] == "paper_scale:3:1"
    assert "4 runs of the 35 deg case at the paper's scale: `group1_slope`'s row, its 2 step twins " \
           "(`studies/paper_twins`), and 1 packed from another seed" in P.spread_sentence("paper", *got["paper"])
    tables[("paper_twins", "params.table")] = (["a", "b", "c"], twins)        # one step twin not run
    assert P.twin_spreads()["paper"] == ({"peak_impact_N": 0.45}, "reference_scale:4")
