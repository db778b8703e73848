"""The parametric-study layer (studies/): tables, the failure-mode classifier, and the smoke
pipeline (two test-preset dry runs through yade, then studies.summarize) for Group I."""
import glob
import math
import os
import subprocess
import time

import numpy as np
import pytest

from studies import runs as R
from studies.failure_modes import classify

pytestmark = pytest.mark.xdist_group("test_studies")   # module fixtures: one worker runs the file

STUDIES_DIR = os.path.join(R.REPO, "studies")
TABLES = sorted(glob.glob(os.path.join(STUDIES_DIR, "*", "*.table")))
STUDY_TABLES = [(os.path.dirname(t), t) for t in TABLES] + [
    (os.path.join(STUDIES_DIR, n), R.default_table(os.path.join(STUDIES_DIR, n)))
    for n, info in R.STUDIES.items() if "table" in info]


def test_every_study_has_a_table_and_a_smoke_table():
    for name, info in R.STUDIES.items():
        d = os.path.join(STUDIES_DIR, name)
        assert os.path.isfile(R.default_table(d)), name
        assert os.path.isfile(os.path.join(d, "smoke.table")), name
        assert len(R.read_table(os.path.join(d, "smoke.table"))) == 2, name


@pytest.mark.parametrize("study_dir,table", STUDY_TABLES,
                         ids=[os.path.relpath(t, R.REPO) for _, t in STUDY_TABLES])
def test_table_parses_with_yade_and_names_are_unique(study_dir, table):
    yade_utils = pytest.importorskip("yade.utils")
    theirs = yade_utils.TableParamReader(table).paramDict()
    ours = R.read_table_raw(table)
    assert sorted(theirs) == sorted(ours)
    for line in ours:
        assert theirs[line] == ours[line]
    mod = R.scene_module(study_dir)
    names = []
    for line, desc, p, stem in R.study_rows(study_dir, table):
        assert set(theirs[line]) - {"description"} <= set(mod.DEFAULTS), (line, theirs[line])
        # the naming and the validation are the scene's own
        scene = mod.scene_from_params(p)
        assert scene.name == stem and os.path.basename(scene.outputs.h5_path) == f"{stem}.h5"
        names.append(stem)
    assert len(set(names)) == len(names), names
    if os.path.basename(table) == "smoke.table":
        assert {p["preset"] for *_, p, _ in R.study_rows(study_dir, table)} == {"test"}
        if R.STUDIES[os.path.basename(study_dir)]["kind"] != "cables":
            assert {p["fluid"] for *_, p, _ in R.study_rows(study_dir, table)} == {"dry"}


def test_file_names_are_unique_across_studies():
    seen = {}
    for study_dir, table in STUDY_TABLES:
        if R.STUDIES[os.path.basename(study_dir)]["kind"] == "cables":
            continue
        for line, _, _, stem in R.study_rows(study_dir, table):
            assert stem not in seen, (stem, seen.get(stem), table)
            seen[stem] = f"{table}:{line}"


def test_tables_set_the_study_parameters():
    def rows(name):
        return [p for _, _, p, _ in R.study_rows(os.path.join(STUDIES_DIR, name))]
    g1 = rows("group1_slope")
    assert [p["slope_deg"] for p in g1] == [20, 25, 30, 35]
    assert {p["barrier_height_m"] for p in g1} == {0.74}      # 1.48 m x 1/2 from the study preset
    g2 = rows("group2_solid_fraction")
    assert sorted({p["solid_fraction"] for p in g2}) == [0.0739, 0.1478, 0.2373, 0.3370, 0.4613, 0.4983, 0.5508, 0.6041]
    assert len(g2) == 16 and {p["fluid"] for p in g2} == {"mixture", "dry"}
    fs = rows("failure_strength")
    assert [p["bond_strength_Pa"] for p in fs] == [s * 1e6 for s in range(7, 26)]
    assert {p["bond_k_n_per_area_N_m3"] for p in fs} == {4e8}
    fk = rows("failure_stiffness")
    assert {p["bond_strength_Pa"] for p in fk} == {5e6, 13e6, 20e6} and len(fk) == 15
    assert min(p["bond_k_n_per_area_N_m3"] for p in fk) == 1.5e8 and max(p["bond_k_n_per_area_N_m3"] for p in fk) == 2.5e8
    bt = rows("barrier_types")
    assert [p["barrier_type"] for p in bt] == ["I", "II", "III"]
    assert {p["barrier_height_m"] for p in bt} == {0.53} and {p["solid_fraction"] for p in bt} == {0.2373}
    assert {p["preset"] for n in ("group1_slope", "group2_solid_fraction", "failure_strength", "failure_stiffness",
                                   "barrier_types") for p in rows(n)} == {"study"}
    ac = {desc: p for _, desc, p, _ in R.study_rows(os.path.join(STUDIES_DIR, "accuracy_cost"))}
    assert ac["finest"]["dt_s"] == 5e-7 and {p["preset"] for p in ac.values()} == {"reference"}
    # the coupling interval is held near 1e-4 s of simulated time where the step changes
    assert ac["finest"]["coupling_interval_steps"] * ac["finest"]["dt_s"] == pytest.approx(1e-4)


# ---------------------------------------------------------------------------------------
# accuracy-cost ladder

def test_ladder_errors_and_pareto_front():
    from studies.ladder import errors, knob_of, pareto, reference_of
    ref = dict(peak_impact_N=100.0, peak_impact_smoothed_N=80.0, stationary_impact_N=50.0, retained_mass_kg=10.0,
               max_elongation_m=0.1, t_peak_impact_s=1.0, broken_bonds=0)
    m = dict(ref, peak_impact_N=103.0, retained_mass_kg=9.0, t_peak_impact_s=1.02, broken_bonds=2)
    e = errors(m, ref)
    assert e["peak_impact_N"] == pytest.approx(0.03) and e["retained_mass_kg"] == pytest.approx(0.1)
    assert e["design"] == pytest.approx(0.1) and e["broken_bonds"] == 2
    assert e["peak_impact_smoothed_N"] == 0 and e["design_smoothed"] == pytest.approx(0.1)
    assert e["t_peak_impact_s"] == pytest.approx(0.02)
    # (cost, error): (3, 0.2) is beaten by (2, 0.1); ties on both kept
    assert pareto([(1, 0.5), (2, 0.1), (3, 0.2), (4, 0.01), (4, 0.01)]) in ([0, 1, 3, 4], [0, 1, 4, 3])
    assert knob_of("dt_safety_0.2") == "dt_safety" and knob_of("weak_breakage_10") == "weak_breakage"
    assert knob_of("base_noise") == "base" and reference_of("weak_breakage_100") == "weak_breakage_1"
    assert reference_of("weak_sweep_1000") == "weak_sweep_1"
    with pytest.raises(ValueError):
        knob_of("unknown_knob")


def test_sweep_delays_count_yades_own_breaks_and_how_late_each_was_logged():
    """Bond 3 broke natively at step 120 in the reference, found at step 200 in the row; bond
    5 by the combined criterion at step 90 in both; bond 8 only in the row."""
    from sim.engines.breakage import CRITERIA, LOG_FIELDS
    from studies.ladder import sweep_delays

    def log(*rows):
        out = np.zeros((len(rows), len(LOG_FIELDS)))
        for k, (it, bond, crit) in enumerate(rows):
            out[k, [LOG_FIELDS.index("iter"), LOG_FIELDS.index("bond"), LOG_FIELDS.index("criterion")]] = (
                it, bond, CRITERIA.index(crit))
        return out
    ref = log((90, 5, "sigma_max"), (120, 3, "tension_native"))
    row = log((90, 5, "sigma_max"), (200, 3, "tension_native"), (300, 8, "shear_native"))
    assert sweep_delays(row, ref) == ("3 breaks, 2 YADE's own, logged 0 to 80 steps from the reference's, "
                                      "1 bonds broken in one run only")


def test_seed_spreads_group_by_fidelity():
    from studies.ladder import RELATIVE, seed_spreads
    def run(peak):
        return {"m": {k: 1.0 for k in RELATIVE} | {"peak_impact_N": peak}}
    runs = {"seed_quick_0": run(90.0), "seed_quick_1": run(110.0), "seed_study_0": run(5.0), "finest": run(1.0)}
    out = seed_spreads(runs)
    assert list(out) == ["quick"]            # one study member: no spread
    stats, n = out["quick"]
    assert n == 2 and stats["peak_impact_N"][:2] == (100.0, pytest.approx(0.2))
    assert stats["peak_impact_N"][2] == pytest.approx(math.sqrt(200.0) / 100.0)
    assert stats["retained_mass_kg"] == (1.0, 0.0, 0.0)


def test_smoothed_peak_is_the_largest_running_mean():
    t = np.arange(0, 1, 0.01)
    f = np.zeros_like(t)
    f[50] = 100.0                                   # one report: 100 N
    assert R.smoothed_peak(t, f, window_s=0.05) == pytest.approx(20.0)
    f[60:70] = 10.0                                 # a sustained 10 N over 0.1 s
    assert R.smoothed_peak(t, f[:], window_s=0.05) == pytest.approx(20.0)
    assert R.smoothed_peak(t, np.full_like(t, 3.0)) == pytest.approx(3.0)


def test_accuracy_cost_smoke_pipeline(tmp_path):
    pytest.importorskip("yade")
    study = os.path.join(STUDIES_DIR, "accuracy_cost")
    table = os.path.join(study, "smoke.table")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    for line, desc, p, stem in R.study_rows(study, table):
        env["YADE_BATCH"] = f"{table}:{line}"
        out = subprocess.run(["yade", "-n", "-x", os.path.join(R.REPO, "yade_scripts", "debris_impact.py")],
                             cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    subprocess.run(["/usr/bin/python3", "-m", "studies.ladder", study, str(tmp_path), "--table", "smoke.table"],
                   cwd=R.REPO, check=True, capture_output=True, timeout=300)
    md = (tmp_path / "summary.md").read_text()
    assert "| finest |" in md and "| dt_safety_0.5 |" in md and "Missing" not in md
    assert (tmp_path / "error_vs_cost.png").stat().st_size > 1000


# ---------------------------------------------------------------------------------------
# classifier

NET = dict(y0_m=0.0, height_m=1.0, z0_m=0.0, width_m=1.2)


def log(points, t0=1.0, dt=0.01):
    """A break log from (eta, zeta) pairs, in time order."""
    pts = np.asarray(points, float).reshape(-1, 2)
    return {"time_s": t0 + dt * np.arange(len(pts)), "y_m": pts[:, 0] * NET["height_m"],
            "z_m": pts[:, 1] * NET["width_m"]}


def test_no_breaks_moderate_deformation_is_none():
    assert classify(None, NET, 0.1)[0] == "none"
    assert classify(log([]), NET, 0.25)[0] == "none"      # exactly at the threshold: not excessive


def test_no_breaks_excessive_deformation_is_mode_IV():
    mode, why = classify(log([]), NET, 0.3)
    assert mode == "IV" and "0.25" in why
    assert classify(log([]), NET, 0.3, deformation_fraction=0.5)[0] == "none"


def test_mode_I_bottom_then_lateral():
    pts = [(0.02, 0.5), (0.03, 0.45), (0.02, 0.55), (0.05, 0.3), (0.04, 0.7)]
    pts += [(0.3, 0.02), (0.5, 0.98), (0.6, 0.03), (0.7, 0.97)] * 3
    mode, why = classify(log(pts), NET, 0.2)
    assert mode == "I" and "reach the lateral edges" in why


def test_mode_II_from_the_centre():
    pts = [(0.5, 0.5), (0.45, 0.55), (0.55, 0.45), (0.5, 0.4)] + [(0.05, 0.5)] * 10
    assert classify(log(pts), NET, 0.2)[0] == "II"


def test_mode_III_centre_and_bottom_at_once():
    pts = [(0.5, 0.5), (0.02, 0.5), (0.5, 0.45), (0.03, 0.4)] + [(0.3, 0.5)] * 20
    assert classify(log(pts), NET, 0.2)[0] == "III"


def test_single_break():
    assert classify(log([(0.02, 0.5)]), NET, 0.0)[0] == "I"
    assert classify(log([(0.5, 0.5)]), NET, 0.0)[0] == "II"
    assert classify(log([(0.6, 0.01)]), NET, 0.0)[0] == "I"       # a lateral edge is an edge


def test_time_order_not_log_order_and_clipping():
    # the log is out of time order: the earliest breaks are central
    lg = {"time_s": np.array([2.0, 2.1, 2.2, 1.0, 1.1, 1.2]),
          "y_m": np.array([0.01, 0.02, 0.01, 0.5, 0.55, 0.6]),
          "z_m": np.array([0.6, 0.5, 0.7, 0.6, 0.55, 0.65])}
    assert classify(lg, NET, 0.0)[0] == "II"
    # below the bed / outside the net: clipped onto the edge
    assert classify(log([(-0.1, 0.5), (-0.05, 1.3), (0.0, 0.5)]), NET, 0.0)[0] == "I"


def test_initiation_set_size():
    # 100 breaks: the first ceil(0.1 * 100) = 10 decide; 10 central then 90 at the bottom
    pts = [(0.5, 0.5)] * 10 + [(0.02, 0.5)] * 90
    assert classify(log(pts), NET, 0.0)[0] == "II"
    assert classify(log(pts), NET, 0.0, initial_fraction=0.5)[0] == "I"


# ---------------------------------------------------------------------------------------
# smoke pipeline, Group I: two dry test-preset runs (a few seconds each) then summarize

@pytest.fixture(scope="module")
def group1_smoke(tmp_path_factory):
    """The two rows of group1_slope/smoke.table run as yade-batch runs them: one ``yade -x``
    process a row, YADE_BATCH=<table>:<line>, in the results folder."""
    pytest.importorskip("yade")
    study = os.path.join(STUDIES_DIR, "group1_slope")
    table = os.path.join(study, "smoke.table")
    results = tmp_path_factory.mktemp("group1_smoke") / "results"
    results.mkdir()
    rows = R.study_rows(study, table)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.time()
    for line, desc, p, stem in rows:
        env["YADE_BATCH"] = f"{table}:{line}"
        out = subprocess.run(["yade", "-n", "-x", os.path.join(R.REPO, "yade_scripts", "debris_impact.py")],
                             cwd=results, env=env, capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
        assert (results / f"{stem}.h5").is_file(), os.listdir(results)
    print(f"two smoke runs: {time.time() - t0:.1f} s")
    return study, results, rows


def test_group1_smoke_pipeline(group1_smoke, tmp_path):
    study, results, rows = group1_smoke
    assert len(rows) == 2
    subprocess.run(["/usr/bin/python3", "-m", "studies.summarize", study, str(results), "--table", "smoke.table"],
                   cwd=R.REPO, check=True, capture_output=True, timeout=300)
    for fig in ("fig05_impact_force_vs_time", "fig06_mean_velocity", "fig07_peak_force_vs_velocity"):
        assert (results / f"{fig}.png").stat().st_size > 1000
    md = (results / "summary.md").read_text()
    for line, desc, p, stem in rows:
        assert desc in md and f"{stem}.h5" in md
    assert "Peak impact force grows with slope angle" in md and "Missing runs" not in md
    # a four-row table whose files are nowhere (its tag names no kept run): every row is listed as missing
    from studies.summarize import summarize
    absent = tmp_path / "absent.table"
    absent.write_text(open(os.path.join(study, "params.table")).read().replace("'_g1'", "'_g1_absent'"))
    res = summarize(study, str(tmp_path / "full"), table=str(absent), extra_dirs=[str(results)])
    assert len(res["missing"]) == 4 and "Missing runs" in open(res["summary"]).read()


def test_regenerate_picks_the_table_the_files_belong_to(group1_smoke, tmp_path, monkeypatch):
    """regenerate over a copy of the study folder holding the smoke runs' files."""
    import shutil
    from studies import regenerate
    _, results, rows = group1_smoke
    study = tmp_path / "group1_slope"
    (study / "smoke").mkdir(parents=True)
    for t in ("params.table", "smoke.table"):
        shutil.copy(os.path.join(STUDIES_DIR, "group1_slope", t), study / t)
    for *_, stem in rows:
        shutil.copy(results / f"{stem}.h5", study / "smoke" / f"{stem}.h5")
    monkeypatch.setattr(regenerate, "STUDIES_DIR", str(tmp_path))
    out = regenerate.regenerate()
    assert out == [str(study / "smoke" / "summary.md")]
    md = open(out[0]).read()
    assert "smoke.table" in md and "Missing runs" not in md and "fig05_impact_force_vs_time.png" in md


@pytest.mark.parametrize("strengths,broken,verdict", [
    ((7, 8, 18, 19, 20), (9, 5, 2, 0, 0), "holds"),                 # transition in (18, 19]
    ((7, 13, 19, 25), (9, 3, 0, 0), "cannot be evaluated"),         # (13, 19]: too coarse
    ((7, 13, 19, 25), (9, 3, 1, 0), "cannot be evaluated"),         # (19, 25]: may be 20
    ((7, 10, 13, 16), (9, 0, 0, 0), "does not hold"),               # (7, 10]: below 17
    ((7, 13, 25), (0, 0, 0), "does not hold"),                      # nothing breaks
    ((7, 13, 22), (3, 3, 3), "does not hold"),                      # breaks beyond 21
    ((7, 13), (3, 3), "cannot be evaluated"),                       # no intact run
])
def test_strength_transition_verdict(strengths, broken, verdict):
    from studies.claims import strength_transition_verdict
    assert strength_transition_verdict(strengths, broken).startswith(verdict)


@pytest.mark.parametrize("phis,vals,verdict", [
    ((0.1, 0.3, 0.5508, 0.6041), (1.0, 2.0, 3.0, 3.1), "holds"),          # slope above 1.9 < 0.5 x 4.44
    ((0.1, 0.3, 0.5508, 0.6041), (1.0, 2.0, 3.0, 4.5), "does not hold"),  # keeps rising: 28 > 2.2
    ((0.1, 0.3, 0.5508, 0.6041), (1.0, 3.0, 2.0, 2.0), "does not hold"),  # not rising below
    ((0.2373, 0.4983, 0.6041), (1.0, 2.0, 2.1), "holds"),                 # pivot 49.83 %: 0.94 < 0.5 x 3.83
    ((0.2373, 0.4983, 0.6041), (2.0, 1.0, 1.0), "does not hold"),         # falls below the threshold
    ((0.2373, 0.4983, 0.6041), (1.0, 2.0, 2.5), "does not hold"),         # 4.7 > 0.5 x 3.83
    ((0.4983, 0.6041), (1.0, 1.0), "cannot be evaluated"),                # one run below
    ((0.2373, 0.4983), (1.0, 2.0), "cannot be evaluated"),                # none above
])
def test_growth_then_level(phis, vals, verdict):
    from studies.claims import growth_then_level
    got, _ = growth_then_level(phis, vals)
    assert got.startswith(verdict), got
    assert ("no run at 55.08 %" in got) == (verdict != "cannot be evaluated" and 0.5508 not in phis)


def test_loaded_cable_claim():
    from studies.claims import cables_claims

    def run(loaded, largest):
        disp = {f"max_displacement_cable_{c}_m": (0.05 if c == largest else 0.01 * c / 6) for c in range(1, 7)}
        return {"p": {"loaded_cable": loaded}, "m": disp}
    assert cables_claims([run(2, 2), run(5, 5)], 2)[0].verdict == "holds"
    c = cables_claims([run(2, 2), run(5, 4)], 3)[0]
    assert c.verdict.startswith("does not hold (1 of 2 runs)") and "(on 2 of 3 runs)" in c.verdict
    assert "largest No. 4" in c.numbers
    assert cables_claims([], 3)[0].verdict.startswith("cannot be evaluated")


def _stiffness_run(strength_MPa, k, force_N, mode):
    return {"p": {"bond_strength_Pa": strength_MPa * 1e6, "bond_k_n_per_area_N_m3": k},
            "m": {"max_tensile_N": force_N, "mode": mode}}


@pytest.mark.parametrize("forces, verdicts", [
    ((30.0, 20.0, 10.0), ("holds", "does not hold", "does not hold")),      # falls with k
    ((10.0, 30.0, 20.0), ("does not hold", "holds", "does not hold")),      # rho 0.5: no consistent trend
    ((10.0, 20.0, 30.0), ("does not hold", "does not hold", "holds")),      # rises with k
])
def test_stiffness_trend_claims_read_the_rank_correlation(forces, verdicts):
    from studies.claims import failure_stiffness_claims
    ks = (1.5e8, 2e8, 2.5e8)
    done = [_stiffness_run(s, k, f, "I") for s in (5, 13, 20) for k, f in zip(ks, forces)]
    trend = {c.text.split(" MPa")[0]: c.verdict for c in failure_stiffness_claims(done, 9) if "Fig. 16" in c.text}
    assert (trend["At 5"], trend["At 13"], trend["At 20"]) == verdicts


def test_stiffness_mode_claims():
    from studies.claims import failure_stiffness_claims
    ks = (1.5e8, 2e8, 2.5e8)
    done = ([_stiffness_run(5, k, 1.0 + i, "I") for i, k in enumerate(ks)]
            + [_stiffness_run(13, k, 1.0 + i, m) for i, (k, m) in enumerate(zip(ks, ("I", "II", "IV")))]
            + [_stiffness_run(20, k, 1.0 + i, m) for i, (k, m) in enumerate(zip(ks, ("IV", "IV", "none")))])
    modes = {c.text.split(" MPa")[0]: c.verdict for c in failure_stiffness_claims(done, 9) if "Fig. 15" in c.text}
    assert modes == {"At 5": "holds", "At 13": "holds", "At 20": "does not hold"}
    one_mode = [_stiffness_run(13, k, 1.0 + i, "I") for i, k in enumerate(ks)]
    c13 = [c for c in failure_stiffness_claims(one_mode, 3) if c.text.startswith("At 13") and "Fig. 15" in c.text]
    assert c13[0].verdict == "does not hold"
    intact = [_stiffness_run(13, k, 1.0 + i, m) for i, (k, m) in enumerate(zip(ks, ("IV", "none", "none")))]
    c13 = [c for c in failure_stiffness_claims(intact, 3) if c.text.startswith("At 13") and "Fig. 15" in c.text]
    assert c13[0].verdict == "does not hold"      # an intact net is no failure mode
    missing = [c for c in failure_stiffness_claims(one_mode, 3) if c.text.startswith("At 5")]
    assert all(c.verdict.startswith("cannot be evaluated") for c in missing)


def test_an_intact_run_stands_for_the_same_scene_at_a_higher_strength():
    from studies.summarize import implied_by_intact

    def row(line, strength_MPa, k=4e8):
        return (line, f"s{strength_MPa}", {"bond_strength_Pa": strength_MPa * 1e6, "bond_k_n_per_area_N_m3": k,
                                           "tag": f"_s{strength_MPa}", "seed": 0}, f"stem{line}")

    def done(r, broken, utilisation):
        return dict(line=r[0], desc=r[1], p=r[2], stem=r[3], path=f"/x/{r[3]}.h5", run={},
                    m={"broken_bonds": broken, "max_utilisation": utilisation, "wall_time_s": 100.0})
    intact, broke = done(row(1, 10), 0, 0.5), done(row(2, 6), 3, 1.0)
    got = implied_by_intact(row(3, 20), [intact, broke])
    assert got["implied_by"] == (1, "s10") and got["path"] == "/x/stem1.h5"
    assert got["m"]["max_utilisation"] == pytest.approx(0.25)      # same stresses, twice the strength
    assert math.isnan(got["m"]["wall_time_s"]) and got["p"]["bond_strength_Pa"] == 20e6
    assert implied_by_intact(row(4, 8), [intact, broke]) is None             # below the intact run
    assert implied_by_intact(row(5, 20, k=2e8), [intact, broke]) is None     # another scene
    assert implied_by_intact(row(6, 20), [broke]) is None                    # that net broke
    close = done(row(7, 10), 0, 0.95)
    assert implied_by_intact(row(8, 10.4), [close]) is None                  # would come close to breaking
    assert implied_by_intact(row(9, 11), [close])["m"]["max_utilisation"] == pytest.approx(0.95 * 10 / 11)


# ---------------------------------------------------------------------------------------
# Group II normalises by F_T = m_T g sin(theta), m_T the grains plus the block's water

def _group2_file(path, fluid, peak_N, grains_kg, water_kg):
    """A finished run's file with what the Group II summary reads (synthetic numbers)."""
    import json
    import h5py
    g_sin = 9.81 * math.sin(math.radians(35.0))
    t = np.linspace(0.0, 3.0, 31)
    with h5py.File(path, "w") as f:
        f.attrs["scene"] = json.dumps({"fluid": {"type": "FluidSpec"} if fluid == "mixture" else None})
        f.attrs["wall_time_s"] = 1.0
        for name, values in (("time_s", t), ("retained_fraction", np.full_like(t, 0.9)),
                             ("mean_velocity_x_m_s", np.ones_like(t)), ("mean_velocity_y_m_s", np.zeros_like(t))):
            f.create_dataset(f"series/debris/{name}", data=values[:, None])
        f.create_dataset("series/impact/time_s", data=t[:, None])
        f.create_dataset("series/impact/impact_force_N", data=(peak_N * np.sin(np.pi * t / 3.0))[:, None])
        f.create_dataset("series/net/time_s", data=t[:, None])
        f.create_dataset("series/net/max_elongation_x_m", data=np.full((len(t), 1), 0.01))
        a = f["series/debris"].attrs
        a["initial_mass_kg"], a["water_mass_kg"] = grains_kg, water_kg
        a["F_T_N"], a["F_T_grains_N"] = (grains_kg + water_kg) * g_sin, grains_kg * g_sin


def test_group2_normalises_a_mixture_by_its_grains_and_water(tmp_path):
    """Every row of group2's table as a synthetic file: at each solid fraction phi the grains
    weigh 2650 phi V and the block's water 1000 (1 - phi) V (V = 0.189 m^3, the study block),
    the peak force is 3000 N for the mixture and 2000 N dry. The summary's normalised peaks
    are peak / ((grains + water) g sin 35) for the mixture and peak / (grains g sin 35) dry,
    computed here; the mixture's old normalisation by the grains alone is shown beside it."""
    from studies.formatting import fmt
    from studies.summarize import summarize
    study = os.path.join(STUDIES_DIR, "group2_solid_fraction")
    rows = R.study_rows(study)
    volume_m3 = 0.6 * 0.525 * 0.6
    g_sin = 9.81 * math.sin(math.radians(35.0))
    expected = {}
    for _, _, p, stem in rows:
        phi, fluid = p["solid_fraction"], p["fluid"]
        grains, water = 2650.0 * phi * volume_m3, (1000.0 * (1 - phi) * volume_m3 if fluid == "mixture" else 0.0)
        peak = 3000.0 if fluid == "mixture" else 2000.0
        _group2_file(str(tmp_path / f"{stem}.h5"), fluid, peak, grains, water)
        expected[(fluid, phi)] = (peak / ((grains + water) * g_sin), peak / (grains * g_sin))
    res = summarize(study, str(tmp_path))
    assert not res["missing"] and os.path.isfile(os.path.join(str(tmp_path), "fig08_solid_fraction.png"))
    md = open(res["summary"]).read()
    claims = {line.split("**")[1]: line for line in md.splitlines() if line.startswith("- **")}
    for fluid in ("mixture", "dry"):
        line = claims[f"Normalised peak force ({fluid}) grows with solid fraction up to ~55 %, then levels off"]
        phis = sorted(phi for f, phi in expected if f == fluid)
        paper = ", ".join(f"{100 * phi:.2f} %: {fmt(expected[(fluid, phi)][0], 3)}" for phi in phis)
        assert paper in line
        old = ", ".join(f"{100 * phi:.2f} %: {fmt(expected[(fluid, phi)][1], 3)}" for phi in phis)
        assert (f"over the grains' F_T alone: {old}" in line) == (fluid == "mixture")


def test_a_kept_copy_counts_when_the_results_copy_is_cut_short(tmp_path, monkeypatch):
    """load_done takes the first complete copy of a row's file across its folders: a row
    started again in the results folder (incomplete) does not hide its kept file."""
    from studies import summarize as S
    study = os.path.join(R.REPO, "studies", "group1_slope")
    table = os.path.join(study, "smoke.table")
    results, kept = tmp_path / "results", tmp_path / "kept"
    results.mkdir(), kept.mkdir()
    stems = [stem for _, _, _, stem in R.study_rows(study, table)]
    (results / f"{stems[0]}.h5").write_text("cut short")
    (kept / f"{stems[0]}.h5").write_text("complete")
    (results / f"{stems[1]}.h5").write_text("cut short")
    monkeypatch.setattr(S, "complete", lambda path: open(path).read() == "complete")
    monkeypatch.setattr(R, "load_run", lambda path: {"path": path})
    monkeypatch.setattr(R, "metrics", lambda run: {})
    rows, done, missing = S.load_done(study, table, [str(results), str(kept)])
    assert [d["path"] for d in done] == [str(kept / f"{stems[0]}.h5")]
    assert [m[2] for m in missing] == [stems[1]]


def test_published_run_times_take_the_kept_copy_past_a_restarted_one(tmp_path, monkeypatch):
    """publish.run_times counts a row's complete kept file when its results copy was started
    again and is not complete yet (the same lookup as load_done)."""
    import h5py
    from studies import publish
    study = os.path.join(R.REPO, "studies", "group1_slope")
    table = os.path.join(study, "smoke.table")
    results, kept = tmp_path / "results", tmp_path / "kept"
    results.mkdir(), kept.mkdir()
    stems = [stem for _, _, _, stem in R.study_rows(study, table)]
    for folder, complete in ((results, False), (kept, True)):
        with h5py.File(folder / f"{stems[0]}.h5", "w") as f:
            if complete:
                f.attrs["wall_time_s"], f.attrs["cpu_time_s"] = 100.0, 90.0
    monkeypatch.setattr(R, "kept_folder", lambda study, table: str(kept))
    assert publish.run_times(study, str(results), table) == (1, 100.0, 90.0)


def test_scene_changes_name_what_the_code_builds_differently_now():
    """A run's recorded scene against the one its row builds now: equal but for the output
    path gives nothing; a changed value and a field the run's version lacked are named."""
    import json
    study = os.path.join(STUDIES_DIR, "group1_slope")
    _, _, p, _ = R.study_rows(study, os.path.join(study, "smoke.table"))[0]
    mod = R.scene_module(study)
    recorded = json.loads(mod.scene_from_params(p).to_json())
    recorded["outputs"]["h5_path"] = "/elsewhere/run.h5"
    assert R.scene_changes(recorded, p, mod) == {}
    now_interval = recorded["barrier"]["breakage_max_interval_steps"]
    recorded["barrier"]["breakage_max_interval_steps"] = now_interval + 7
    del recorded["run"]["dt_safety"]
    recorded["barrier"]["retired_field"] = 3
    assert R.scene_changes(recorded, p, mod) == {
        "barrier/breakage_max_interval_steps": (now_interval + 7, now_interval),
        "barrier/retired_field": (3, R.ABSENT),
        "run/dt_safety": (R.ABSENT, p["dt_safety"])}
