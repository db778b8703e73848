"""Tier 2: the barrier is at rest when the debris arrives (issue 12 item 10).

The debris-impact presets settle the net alone under gravity (``Barrier.settle_unbalanced_ratio``)
and release the debris onto it at t = 0. The bound on the net's motion until the first grain
reaches it comes from energy. Released from rest, the net keeps its energy above its
equilibrium, E_res, until the debris touches it (elastic bonds, no damping, nothing else
touches it): its kinetic energy stays below E_res, a node's speed below sqrt(2 E_res / m).
Linear about its equilibrium (stiffness K), with the residual force r at release (bond forces
plus the true weights f): E_res = r K^-1 r / 2 <= |r|^2 / (2 lambda_1), lambda_1 the stiffness
of its slowest mode phi_1; and the energy it rings with when released unstressed, E_0 =
f K^-1 f / 2 = sum(m g . delta) / 2 (delta: the settled sag), is >= (f . phi_1)^2 / (2 lambda_1)
= c_1 |f|^2 / (2 lambda_1). So E_res <= (|r| / |f|)^2 E_0 / c_1, with c_1 = (8 / pi^2)^2 the
share of a uniform load in the slowest mode of a membrane anchored at its bottom and sides (a
quarter sine up, a half sine across). Leap-frog's kinetic energy at the step dt overshoots the
invariant by up to 1 / (1 - (omega dt / 2)^2) <= 1 / (1 - dt_safety^2).
"""
import dataclasses
import math

import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

from base.scene import Barrier, RunControl, Scene
from base.validate import ParameterError
from sim import debris_impact
from sim.build import build
from sim.checkpoint import resume
from sim.run import run

C1 = (8.0 / math.pi ** 2) ** 2
CHUNK_STEPS = 100


def preset_scene(out_dir, **overrides):
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(out_dir), **overrides}
    return debris_impact.scene_from_params(params)


def node_state(ids):
    from yade import O
    pos = np.array([tuple(O.bodies[i].state.pos) for i in ids])
    vel = np.array([tuple(O.bodies[i].state.vel) for i in ids])
    ang = np.array([tuple(O.bodies[i].state.angVel) for i in ids])
    return pos, vel, ang


def test_the_settled_net_stays_at_rest_until_the_debris_arrives(tmp_path):
    from yade import O
    scene = preset_scene(tmp_path)
    target = scene.barrier.settle_unbalanced_ratio
    assert target > 0, "the debris-impact presets settle their net"
    built = build(scene)
    placed, node = built.placed, scene.barrier.node
    free = [int(i) for i in placed.body_ids[~placed.net.anchored]]
    mass = node.density_kg_m3 * 4.0 / 3.0 * math.pi * node.radius_m ** 3
    inertia = 0.4 * mass * node.radius_m ** 2
    assert O.time == 0.0 and O.iter == 0
    for i in free:                                  # the true masses back, at rest
        st = O.bodies[i].state
        assert st.mass == pytest.approx(mass, rel=1e-12)
        assert tuple(st.inertia) == pytest.approx((inertia,) * 3, rel=1e-12)
    pos0, vel0, ang0 = node_state(free)
    assert not vel0.any() and not ang0.any()
    sag = pos0 - placed.net.nodes[~placed.net.anchored]
    g = np.asarray(scene.gravity_m_s2)
    e_0 = 0.5 * mass * float(np.sum(sag @ g))       # what the unstressed net would ring with
    assert e_0 > 0 and sag[:, 0].max() > 0          # it sagged down the slope

    O.run(1, True)                                  # the forces at the released state
    residual = np.array([tuple(O.forces.f(i)) for i in free]) + mass * g
    bond_force = max((i.phys.normalForce + i.phys.shearForce).norm()
                     for i in built.bond_reader.interactions if i is not None)
    assert np.linalg.norm(residual, axis=1).mean() / bond_force < target
    rho2 = np.sum(residual ** 2) / (len(free) * float(mass * np.linalg.norm(g)) ** 2)
    e_bound = rho2 * e_0 / C1 / (1.0 - scene.run.dt_safety ** 2)

    grains = [int(i) for i in built.debris.ids]
    reach_x = placed.net.nodes[:, 0].min() - node.radius_m \
        - scene.debris.max_impact_speed_m_s * CHUNK_STEPS * O.dt
    ke_max = speed_max = 0.0
    while True:
        O.run(CHUNK_STEPS, True)
        assert built.watchdog.error is None
        front = max(O.bodies[i].state.pos[0] + O.bodies[i].shape.radius for i in grains
                    if O.bodies[i] is not None)
        if front >= reach_x:
            break
        _, vel, ang = node_state(free)
        ke = 0.5 * mass * np.sum(vel ** 2) + 0.5 * inertia * np.sum(ang ** 2)
        ke_max, speed_max = max(ke_max, ke), max(speed_max, float(np.linalg.norm(vel, axis=1).max()))
    assert O.time > 0.3, "the debris needs longer than that to reach the net"
    assert ke_max <= e_bound
    assert speed_max <= math.sqrt(2.0 * e_bound / mass)

    built.writer.flush()
    with h5py.File(scene.outputs.h5_path, "r") as f:
        assert f.attrs["settled_max_elongation_x_m"] == pytest.approx(sag[:, 0].max(), rel=1e-12)
        assert 0 < f.attrs["settled_centre_sag_x_m"] <= f.attrs["settled_max_elongation_x_m"]
        assert f.attrs["settle_steps"] > 0 and f.attrs["settle_unbalanced_ratio"] < target


def test_a_resumed_run_does_not_settle_again(tmp_path, capsys):
    scene = preset_scene(tmp_path, end_time_s=0.15, checkpoint_interval_s=0.1)
    run(build(scene), end_time_s=0.12, progress=False)      # a checkpoint at 0.1 s
    assert "[settle]" in capsys.readouterr().out
    resumed = resume(scene)
    assert resumed.settled is None and "[settle]" not in capsys.readouterr().out
    run(resumed, progress=False)
    with h5py.File(scene.outputs.h5_path, "r") as f:
        assert f.attrs["settled_max_elongation_x_m"] > 0   # the first run's, kept


def test_a_coupled_run_starts_its_solver_on_the_settled_net(tmp_path):
    import fluid
    from yade import O
    if not fluid.solver_built():
        pytest.skip("solver not built (make setup)")
    built = build(preset_scene(tmp_path, fluid="mixture", end_time_s=0.1))
    try:
        c = built.coupling
        assert built.settled is not None and O.time == 0.0
        assert c.exchanges == 0 and c.client.time_s == 0.0      # no fluid step while settling
        free = built.placed.body_ids[~built.placed.net.anchored]
        settled, _, _ = node_state([int(i) for i in free])
        O.run(built.coupling_interval_steps, True)
        assert c.error is None and c.exchanges == 1
        c.collect()                         # the first step, run beside the DEM's
        assert c.client.time_s == pytest.approx(O.time, rel=1e-9)
        moved, _, _ = node_state([int(i) for i in free])
        # the net stays where it settled: the drag of still air on it is nil
        assert np.abs(moved - settled).max() < 1e-3 * built.settled.max_elongation_x_m
    finally:
        built.coupling.stop()


def test_a_settle_that_misses_its_target_stops_the_build(tmp_path):
    scene = preset_scene(tmp_path)
    net_only = Scene.in_channel(scene.channel, run=scene.run, barrier=dataclasses.replace(
        scene.barrier, settle_unbalanced_ratio=1e-4, settle_max_steps=50))
    with pytest.raises(ParameterError, match="settle_max_steps=50"):
        build(net_only)


def test_a_relaxation_run_does_not_settle_first():
    with pytest.raises(ParameterError, match="settle_unbalanced_ratio.*relaxation"):
        Scene(barrier=Barrier(settle_unbalanced_ratio=1e-4), run=RunControl(relaxation="mass_scaled"))
    with pytest.raises(ParameterError, match="settle_unbalanced_ratio"):
        Barrier(settle_unbalanced_ratio=-1e-4)


def test_a_net_free_at_its_foot_is_not_settled_above_a_bed(tmp_path):
    """The net settles before the bed exists: one anchored only at its sides would sag through
    it, so a channel scene refuses to settle it and says which setting to change."""
    scene = preset_scene(tmp_path)
    sides_only = dataclasses.replace(scene.barrier, net_params=scene.barrier.net_params
                                     + (("anchor_edges", ("left", "right")),))
    with pytest.raises(ParameterError, match="bottom edge anchored"):
        build(dataclasses.replace(scene, barrier=sides_only))
