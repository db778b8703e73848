"""Tier 2: hard cases stay numerically stable (issue "hard cases"), each a short scene.

Every case asserts no NaN or infinity, a bounded energy (the bound and why are stated), and
its physical outcome."""
import math

import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

from sim import debris_impact
from sim.build import build
from sim.geometry import Channel
from sim.run import run
from sim.scene import Barrier, Debris, LooseSphere, RunControl, Scene, Walls
from sim.contacts import ContactMaterial


def finite_series(path):
    with h5py.File(path) as f:
        for group in f["series"]:
            for name in f["series"][group]:
                assert np.all(np.isfinite(f["series"][group][name][:])), f"{group}/{name}"


def test_elastic_bounces_with_e_1_keep_their_energy():
    """A sphere bouncing on the bed with e = 1 and no damping anywhere (Mindlin's viscous
    term is zero at e = 1, Newton's damping off): kinetic + potential energy after 10
    bounces within 0.5 % of the start, at dt_safety = 0.2. The leap-frog integrator is
    symplectic: its energy error oscillates with the step (relative O((omega dt)^2) during a
    contact) instead of accumulating. Measured: -0.11 % at 0.2, -0.06 % at 0.1; at the default
    0.5 a bounce GAINS 0.6 % (+5.7 % after 10), so near-elastic scenes need the smaller
    safety factor (README)."""
    from yade import O
    r = 0.04
    ch = Channel(slope_deg=0.0)
    elastic = ContactMaterial(restitution=1.0)
    wall = ContactMaterial(young_Pa=700e9, restitution=1.0)
    scene = Scene.in_channel(ch, debris=Debris(spheres=(LooseSphere((1.0, 0.5, 0.6), r),),
                                              material=elastic, max_impact_speed_m_s=4.0),
                             walls=Walls(faces=("bed",), material=wall),
                             run=RunControl(end_time_s=10.0, watchdog_interval_steps=0, dt_safety=0.2))
    built = build(scene)
    body = O.bodies[int(built.debris.ids[0])]
    g = 9.81

    def energy():
        return 0.5 * body.state.mass * body.state.vel.squaredNorm() + body.state.mass * g * (body.state.pos[1] - r)

    e0 = energy()
    bounces, was_falling = 0, True
    for _ in range(1000000):                # a bounce: the vertical velocity turns upward
        O.step()
        rising = body.state.vel[1] > 0
        if was_falling and rising:
            bounces += 1
            if bounces == 10:
                break
        was_falling = not rising
    assert bounces == 10 and math.isfinite(body.state.pos[1])
    while body.state.pos[1] < r:            # out of the contact: no elastic energy stored
        O.step()
    assert abs(energy() / e0 - 1) < 5e-3


def test_hanging_net_does_not_drift_once_at_rest():
    """A net anchored at its top edge relaxed to rest, then run on 20,000 more steps with
    the same engines: no node moves more than 1e-9 m (rest is a fixed point, not a drift)."""
    from yade import O
    scene = Scene(name="hanging", barrier=Barrier(barrier_type="hexagonal",
                                                  net_params=(("width_m", 0.24), ("height_m", 0.2),
                                                              ("x0_m", 0.0), ("anchor_edges", ("top",)))),
                  run=RunControl(end_time_s=1e7, dt_safety=0.9, relaxation="mass_scaled",
                                 static_unbalanced_ratio=1e-9, static_check_interval_steps=100))
    built = build(scene)
    run(built, progress=False)
    assert built.static_reached
    before = np.array([tuple(O.bodies[int(i)].state.pos) for i in built.placed.body_ids])
    O.labeledEngine("static_check").dead = True
    O.run(20000, True)
    after = np.array([tuple(O.bodies[int(i)].state.pos) for i in built.placed.body_ids])
    assert np.all(np.isfinite(after))
    assert np.abs(after - before).max() < 1e-9


def test_weak_net_breakage_cascade_frees_the_debris(tmp_path):
    """The test-preset flow on a net 100x weaker than Table 3's (1 MPa): bonds break in a
    cascade, every break is logged once with a valid criterion, the broken count in the
    series equals the log, the kinetic energy never exceeds what the fall can give
    (m g L sin(theta) + m g H cos(theta) over the channel), and grains pass the barrier line."""
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "bond_strength_Pa": 1e6, "end_time_s": 1.2}
    scene = debris_impact.scene_from_params(params)
    built = build(scene)
    run(built, progress=False)
    finite_series(scene.outputs.h5_path)
    with h5py.File(scene.outputs.h5_path) as f:
        log = f["tables/break_log"][:]
        criteria = f["tables/break_log"].attrs["criteria"].split(",")
        broken = f["series/bonds/broken_bonds"][-1, 0]
        ke = f["series/debris/kinetic_energy_J"][:, 0]
        mass = f["series/debris"].attrs["initial_mass_kg"]
        passed = f["series/debris/in_flight_mass_kg"][-1, 0] + f["series/debris/passed_mass_kg"][-1, 0]
    assert len(log) > 10
    assert len(np.unique(log[:, 2])) == len(log)
    assert set(log[:, 8].astype(int)) <= set(range(len(criteria)))
    assert broken == len(log)
    ch = scene.channel
    th = math.radians(ch.slope_deg)
    bound = mass * 9.81 * (ch.length_m * math.sin(th) + ch.height_m * math.cos(th))
    assert ke.max() < bound
    assert passed > 0


def test_densest_packing_in_water_stays_finite(tmp_path):
    """The densest packing the packer reaches in the test block, in water: the exchange
    stays finite, the clamp of eps_f is counted (here: never needed, eps_f > eps_f_min), the
    grains settle without blowing up: kinetic energy below the potential energy of the
    block's fall to the bed (m g H1)."""
    from sim.packing import DebrisSpec, estimated_max_solid_fraction
    block = (0.3, 0.3, 0.32)
    phi_max = estimated_max_solid_fraction(DebrisSpec(block_m=block, solid_fraction=0.3))
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "fluid": "mixture", "solid_fraction": round(phi_max - 0.01, 3),
              "end_time_s": 0.3}
    scene = debris_impact.scene_from_params(params)
    built = build(scene)
    run(built, progress=False)
    finite_series(scene.outputs.h5_path)
    with h5py.File(scene.outputs.h5_path) as f:
        ke = f["series/debris/kinetic_energy_J"][:, 0]
        mass = f["series/debris"].attrs["initial_mass_kg"]
        assert "clamped_cells" in f["series/fluid"]
    assert ke.max() < mass * 9.81 * scene.channel.block_height_m
