"""Tier 2: the mixture (coupled) scene at the ``test`` preset, end to end with the OpenFOAM
solver: the exchange conserves momentum, the water starts in the block's pores, grains stay
accounted for, a dry twin starts no fluid process, and a killed solver stops the run at the
next exchange with its log."""
import json
import os
import signal

import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

import fluid
from sim import debris_impact
from sim.build import build
from sim.run import run

if not fluid.solver_built():
    pytestmark = pytest.mark.skipif(not os.environ.get("CI"), reason="solver not built (make setup)")


def mixture_scene(out_dir, **kw):
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "fluid": "mixture", "out_dir": str(out_dir), **kw}
    return debris_impact.scene_from_params(params)


def test_exchange_conserves_momentum_and_water_fills_the_pores(tmp_path):
    from yade import O
    scene = mixture_scene(tmp_path, end_time_s=0.1)
    built = build(scene)
    c = built.coupling
    for _ in range(5):
        O.run(built.coupling_interval_steps, True)
        assert c.error is None, c.error
        ex = c.last
        on_particles = ex.drag_N.sum(axis=0)
        on_fluid = ex.drag_on_fluid_N().sum(axis=0)
        scale = np.abs(ex.drag_N).sum() + 1e-300
        assert np.all(np.abs(on_particles + on_fluid) <= 1e-12 * scale)
    # water = pore volume of the block: (1 - phi) L1 H1 W1, to the solver's volume error
    channel = scene.channel
    block = channel.block_length_m * channel.block_height_m * channel.width_m
    grains = built.debris.masses.sum() / scene.debris.material.density_kg_m3
    up, down = c.water_volumes_m3(channel.barrier_x_m)
    # eps_f per cell is the cell's mean: water in a cell is alpha eps_f V, exact for cells
    # inside the block; the block's faces cut cells, so allow one cell layer's pore share
    cell_layer = c.mesh.cell_size_m[0] * channel.block_height_m * channel.width_m
    assert abs(up + down - (block - grains)) < 0.5 * cell_layer
    c.stop()


def test_mixture_run_accounts_for_grains_and_water(tmp_path):
    scene = mixture_scene(tmp_path)
    built = build(scene)
    run(built, progress=False)
    with h5py.File(scene.outputs.h5_path) as f:
        d = f["series/debris"]
        total = d["retained_mass_kg"][:, 0] + d["in_flight_mass_kg"][:, 0] + d["passed_mass_kg"][:, 0]
        np.testing.assert_allclose(total, d.attrs["initial_mass_kg"], rtol=1e-12)
        fl = f["series/fluid"]
        for name in ("water_upstream_m3", "water_downstream_m3", "clamped_cells", "bodies_outside_mesh"):
            assert fl[name].attrs["units"] and np.all(np.isfinite(fl[name][:]))
        assert f["series/impact/impact_force_N"][:, 0].max() > 0


def test_dry_twin_starts_no_fluid_process(tmp_path):
    from yade import O
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path)}
    built = build(debris_impact.scene_from_params(params))
    assert built.coupling is None
    assert "fluid_coupling" not in [e.label for e in O.engines]


def test_killed_solver_stops_the_run_at_the_next_exchange(tmp_path):
    from yade import O
    from fluid.client import FluidSolverError
    scene = mixture_scene(tmp_path, end_time_s=5.0)
    built = build(scene)
    os.kill(built.coupling.client.proc.pid, signal.SIGKILL)
    with pytest.raises(FluidSolverError, match="solver"):
        run(built, progress=False)
    # the kill lands before the first exchange's send or before the second's receive; YADE
    # ends the step it paused in, so the run stops at most one step past the second exchange
    assert O.iter <= built.coupling_interval_steps + 1
    with h5py.File(scene.outputs.h5_path) as f:     # the file is intact and says what ran
        assert json.loads(f.attrs["scene"])["name"] == scene.name
    from sim.checkpoint import paths
    assert all(os.path.exists(p) for p in paths(scene, "postmortem"))   # the DEM state it stopped in


def test_paper_preset_is_the_table_1_mixture():
    """Issue 12: the paper preset is the paper's Table 1 case, a mixture (its dry twin by
    `fluid 'dry'`). A preset that fixes a coupling interval applies the drag's response every
    step and holds the solver's step within tau_p, which the interval then does not bound
    (paper_fast); the others take the automatic interval."""
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["paper"], "preset": "paper"}
    scene = debris_impact.scene_from_params(p)
    ch = scene.channel
    assert scene.fluid is not None and scene.coupling.drag == "koch_hill"
    assert (ch.length_m, ch.width_m, ch.block_length_m, ch.block_height_m, ch.barrier_x_m) == \
        (9.0, 1.2, 1.2, 1.05, 6.0)
    assert scene.debris.packing.solid_fraction == 0.4983 and ch.slope_deg == 35.0
    for name, preset in debris_impact.PRESETS.items():
        if "coupling_interval_steps" in preset:
            assert preset["drag_response"] == "per_step" and preset["fluid_step_within_tau_p"], name
    assert debris_impact.DEFAULTS["coupling_interval_steps"] == 0


def test_automatic_interval_builds_without_a_warning(tmp_path):
    """The automatic interval is the longest whole number of steps within tau_p: the scene
    builds without a warning of its own, and the interval check warns at one step more."""
    import types
    import warnings
    from sim.engines.coupling import check_interval
    scene = mixture_scene(tmp_path, end_time_s=0.1)
    root = os.path.dirname(os.path.dirname(os.path.abspath(debris_impact.__file__)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        built = build(scene)
    ours = [w for w in caught if os.path.abspath(w.filename).startswith(root)]
    assert not ours, [str(w.message) for w in ours]
    built.coupling.stop()
    longer = types.SimpleNamespace(debris_radii_m=built.debris_radii_m, placed=built.placed,
                                   coupling_interval_steps=built.coupling_interval_steps + 1)
    with pytest.warns(UserWarning, match="relaxation time"):
        check_interval(scene, longer, built.dt_s)


def test_automatic_interval_without_drag_is_capped(tmp_path):
    """Drag none has no relaxation time (tau_p = inf): the mixture still builds, exchanging
    every MAX_AUTO_INTERVAL_STEPS for the porosity and buoyancy."""
    from sim.engines.coupling import MAX_AUTO_INTERVAL_STEPS
    built = build(mixture_scene(tmp_path, end_time_s=0.1, drag_law="none"))
    assert built.coupling_interval_steps == MAX_AUTO_INTERVAL_STEPS
    built.coupling.stop()


@pytest.mark.parametrize("omp_threads", ["1", "2"])
def test_the_solver_gives_way_to_yades_threads(tmp_path, monkeypatch, omp_threads):
    """Beside two or more OpenMP threads the solver runs at a lower priority than the run."""
    from sim.engines.coupling import SOLVER_NICENESS_BESIDE_THREADS
    monkeypatch.setenv("OMP_NUM_THREADS", omp_threads)
    built = build(mixture_scene(tmp_path, end_time_s=0.01))
    try:
        raised = os.getpriority(os.PRIO_PROCESS, built.coupling.client.proc.pid) - os.getpriority(os.PRIO_PROCESS, 0)
    finally:
        built.coupling.stop()
    assert raised == (SOLVER_NICENESS_BESIDE_THREADS if omp_threads == "2" else 0)
