"""Tier 1/2: every user-facing entry point refuses bad values before anything is simulated,
with a message that names the parameter, the value and the allowed range or choices."""
import math
import os
import warnings

import pytest

from barrier_builders.barrier_types import build_barrier
from base.debris import DebrisSpec
from base.geometry import Channel
from base.materials import BondProperties
from base.scene import Barrier, Coupling, Outputs, PointLoad, RunControl, Scene
from base.validate import ParameterError
from sim import debris_impact


def refused(fn, *words):
    with pytest.raises(ParameterError) as err:
        fn()
    text = str(err.value)
    for w in words:
        assert w in text, f"{w!r} not in {text!r}"
    return text


def impact_params(**kw):
    return {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test", **kw}


@pytest.mark.parametrize("name,value", [("length_m", -1.0), ("width_m", 0.0), ("height_m", -2.0),
                                        ("block_length_m", 0.0)])
def test_negative_or_zero_sizes(name, value):
    refused(lambda: Channel(**{name: value}), name, repr(value), "allowed range")


def test_solid_fraction_beyond_the_packer():
    refused(lambda: DebrisSpec(solid_fraction=0.75), "solid_fraction", "0.75")


def test_barrier_outside_the_channel_or_taller_than_the_domain():
    refused(lambda: Channel(barrier_x_m=12.0), "barrier_x_m", "12.0", "allowed range")
    refused(lambda: debris_impact.scene_from_params(impact_params(barrier_height_m=5.0)),
            "barrier_height_m", "5.0", "allowed range")
    # a tank may be filled by its block, but a barrier stands strictly between block and F3
    full = Channel(length_m=2.0, block_length_m=2.0, barrier_x_m=2.0)
    Scene.in_channel(full)
    refused(lambda: Scene.in_channel(full, barrier=Barrier()), "barrier_x_m", "2.0", "(2, 2)")


def test_net_similarity_needs_a_reduced_preset():
    refused(lambda: debris_impact.scene_from_params(impact_params(net_similarity=True)),
            "net_similarity", "'test'", "full scale", "quick", "reference", "study")
    refused(lambda: debris_impact.scene_from_params(impact_params(length_scale=0.0)),
            "length_scale", "allowed range")


def test_node_inertia_below_the_nodes_own():
    refused(lambda: Barrier(node_inertia_scale=0.5), "barrier.node_inertia_scale", "0.5", "allowed range")


def test_node_spacing_below_a_node_diameter():
    refused(lambda: build_barrier("I", d1_m=0.005), "d1_m", "0.005")
    refused(lambda: build_barrier("II", d2_m=0.008), "d2_m", "0.008")


def test_unknown_names_list_the_valid_ones():
    refused(lambda: Coupling(drag="ergun"), "coupling.drag", "ergun", "koch_hill")
    refused(lambda: Coupling(porosity="voronoi"), "coupling.porosity", "voronoi", "divided")
    refused(lambda: Coupling(buoyancy="magic"), "coupling.buoyancy", "archimedes")
    refused(lambda: Barrier(barrier_type="IV"), "barrier_type", "IV", "III")
    refused(lambda: debris_impact.scene_from_params(impact_params(preset="fast")), "preset", "fast", "quick")


@pytest.mark.parametrize("value", [-1, -3, 2.5])
def test_coupling_interval_must_be_a_non_negative_integer(value):
    refused(lambda: Coupling(interval_steps=value), "coupling.interval_steps", repr(value))


def test_initial_debris_velocity_finite_and_resolved_by_the_step():
    refused(lambda: debris_impact.scene_from_params(impact_params(initial_speed_m_s=15.0)),
            "debris.initial_velocity_m_s", "15.0", "max_impact_speed_m_s", "allowed range")
    refused(lambda: debris_impact.scene_from_params(impact_params(initial_speed_m_s=math.nan)),
            "debris.initial_velocity_m_s", "nan")


def test_bond_strength_and_stiffness_checked():
    refused(lambda: BondProperties(sigma_c_Pa=-1.0), "sigma_c_Pa", "-1.0")
    refused(lambda: BondProperties(k_n_per_area_N_m3=0.0), "k_n_per_area_N_m3", "0.0")
    assert math.isinf(BondProperties(sigma_c_Pa=math.inf).sigma_c_Pa)   # unbreakable is allowed


def test_time_step_above_the_stable_limit_is_refused_unless_forced():
    pytest.importorskip("yade")
    from sim.build import build
    net = Barrier(barrier_type="chain", net_params=(("node_count", 3),))
    refused(lambda: build(Scene(barrier=net, run=RunControl(dt_s=1.0))), "run.dt_s", "stable limit")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        built = build(Scene(barrier=net, run=RunControl(dt_s=1.0, force_dt=True)))
    assert built.dt_s == 1.0
    assert any("exceeds the stable limit" in str(w.message) for w in caught)


def test_fluid_without_coupling_or_channel_is_refused():
    from base.fluid import FluidSpec
    refused(lambda: Scene(fluid=FluidSpec()), "fluid and coupling")


def test_watchdog_stops_a_blowing_up_run_with_a_diagnosis(tmp_path):
    """A forced time step 50x the stable one makes a bonded chain explode; the watchdog
    stops the run naming the runaway energy, leaves a checkpoint and an HDF5 file that opens."""
    pytest.importorskip("yade")
    import h5py
    from sim.build import build
    from sim.checkpoint import paths
    from sim.run import run
    from sim.engines.watchdog import WatchdogError
    net = Barrier(barrier_type="chain", net_params=(("node_count", 6),))
    probe = build(Scene(barrier=net))
    limit = probe.dt_limit_s
    scene = Scene(barrier=net, point_loads=(PointLoad(points_m=((0.0, 0.005, 0.1),), force_N=(1.0, 0.0, 0.0)),),
                  outputs=Outputs(h5_path=str(tmp_path / "boom.h5"), report_interval_s=1e-3),
                  run=RunControl(end_time_s=1000 * limit * 50, dt_s=50 * limit, force_dt=True,
                                 watchdog_interval_steps=10))
    built = build(scene)
    with pytest.raises(WatchdogError) as err:
        run(built, progress=False)
    assert "kinetic energy" in str(err.value) or "non-finite" in str(err.value)
    assert "t = " in str(err.value) and "step" in str(err.value)
    scene_file, state_file = paths(scene, "postmortem")      # the last checkpoint stays as it was
    assert os.path.exists(scene_file) and os.path.exists(state_file)
    assert not os.path.exists(paths(scene)[1])
    with h5py.File(scene.outputs.h5_path) as f:
        assert "series/energy/kinetic_energy_J" in f


def test_watchdog_names_a_grain_through_the_bed_and_a_body_with_a_non_finite_position(tmp_path):
    """The watchdog's position checks on the `test` debris scene: a grain put 0.1 m below the
    bed is named with the bed; a grain whose position is NaN is named as non-finite."""
    pytest.importorskip("yade")
    from yade import O
    from sim.build import build
    built = build(debris_impact.scene_from_params(impact_params(out_dir=str(tmp_path))))
    grain = int(built.debris.ids[7])
    x, _, z = O.bodies[grain].state.pos
    O.bodies[grain].state.pos = (x, -0.1, z)
    built.watchdog()
    assert f"grain {grain} escaped through the bed wall" in str(built.watchdog.error)
    built.watchdog.error = None
    O.bodies[grain].state.pos = (math.nan, 0.5, z)
    built.watchdog()
    assert f"body {grain} has a non-finite position" in str(built.watchdog.error)


def test_unwritable_output_folder_is_refused_before_the_run(tmp_path):
    pytest.importorskip("yade")
    from sim.build import build
    net = Barrier(barrier_type="chain", net_params=(("node_count", 3),))
    missing = tmp_path / "no_such_folder" / "run.h5"
    refused(lambda: build(Scene(barrier=net, outputs=Outputs(h5_path=str(missing)))),
            "outputs.h5_path", "not writable")


@pytest.mark.parametrize("steps,warned", [(20, True), (100, False)])
def test_centre_porosity_warns_when_a_crossing_grain_outruns_the_flow(steps, warned):
    """A 0.08 m grain crossing a face of the study channel's cells (840 of 3.21e-3 m^3) within
    one exchange: the displaced water runs at V_p / (V_cell^(2/3) dt_c), 23.4 m/s at 20 steps
    of 2.63e-5 s, 4.7 m/s at 100, against the scene's 10 m/s bound on the flow."""
    import types
    import numpy as np
    from sim.engines.coupling import check_centre_porosity
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["study"], "preset": "study",
         "fluid": "mixture", "porosity_method": "centre", "coupling_interval_steps": steps}
    scene = debris_impact.scene_from_params(p)
    built = types.SimpleNamespace(debris_radii_m=np.array([0.02, 0.04]), coupling_interval_steps=steps)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        msg = check_centre_porosity(scene, built, 2.63e-5)
    assert (msg is not None) == warned and len(caught) == int(warned)
    if warned:
        assert "coupling.porosity='centre'" in msg and "'caps'" in msg
        from fluid.case import channel_cells
        ch = scene.channel
        cell_m3 = ch.length_m * ch.height_m * ch.width_m / math.prod(channel_cells(ch, scene.fluid.cell_size_m))
        expected = 4.0 / 3.0 * math.pi * 0.04 ** 3 / (cell_m3 ** (2.0 / 3.0) * steps * 2.63e-5)
        speed = float(msg.split("water at about ")[1].split(" m/s")[0])
        assert speed == pytest.approx(expected, rel=5e-3)       # the message's 3 digits
