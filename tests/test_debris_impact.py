"""Tier 2: the dry debris impact at the ``test`` preset, end to end: the run's HDF5 file
holds every series the reporters promise, with units, the mass accounting is exact at every
report, and the grains do reach the barrier (a positive impact force, taken up by the
anchors)."""
import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

from sim import debris_impact
from sim.build import build
from sim.run import run

pytestmark = pytest.mark.xdist_group("test_debris_impact")   # module fixtures: one worker runs the file

SERIES = {
    "debris": ["retained_mass_kg", "in_flight_mass_kg", "passed_mass_kg", "retained_fraction",
               "mean_velocity_x_m_s", "mean_velocity_y_m_s", "max_speed_m_s", "kinetic_energy_J"],
    "impact": ["impact_force_N", "resultant_N"],
    "bonds": ["total_tensile_force_N", "total_force_N", "total_force_single_wire_N",
              "mean_force_per_bond_single_wire_N", "max_bond_force_N", "max_bond_component",
              "max_bond_position_m", "broken_bonds"],
    "net": ["max_elongation_x_m"],
    "anchors": ["reaction_N"],
}


@pytest.fixture(scope="module")
def test_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("impact")
    params = dict(debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], preset="test", out_dir=str(out))
    scene = debris_impact.scene_from_params(params)
    built = build(scene)
    run(built, progress=False)
    return scene.outputs.h5_path


def test_every_series_is_there_with_units(test_run):
    with h5py.File(test_run) as f:
        assert "scene" in f.attrs and "version_yade" in f.attrs and f.attrs["dt_s"] > 0
        for group, names in SERIES.items():
            n = len(f[f"series/{group}/time_s"])
            assert n > 100
            for name in names:
                ds = f[f"series/{group}/{name}"]
                assert len(ds) == n and ds.attrs["units"]
                assert np.all(np.isfinite(ds[:]))
        assert "tables/break_log" in f and "snapshots" in f and "final/node_positions_m" in f


def test_mass_accounting_is_exact_at_every_report(test_run):
    with h5py.File(test_run) as f:
        d = f["series/debris"]
        total = d["retained_mass_kg"][:, 0] + d["in_flight_mass_kg"][:, 0] + d["passed_mass_kg"][:, 0]
        np.testing.assert_allclose(total, d.attrs["initial_mass_kg"], rtol=1e-12)


def test_debris_reaches_the_barrier_and_the_anchors_take_it(test_run):
    with h5py.File(test_run) as f:
        impact = f["series/impact/impact_force_N"][:, 0]
        assert impact.max() > 0
        hit = impact > 0.1 * impact.max()
        resultant = f["series/impact/resultant_N"][hit]
        reaction = f["series/anchors/reaction_N"][hit]
        # the net moves little in the test: its inertia is small against the load, so on
        # average the anchors take the debris' push along the flow
        assert np.mean(reaction[:, 0]) == pytest.approx(-np.mean(resultant[:, 0]), rel=0.2)
