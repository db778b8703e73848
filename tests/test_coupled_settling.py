"""Tier 2: one sphere settling in still liquid, through the whole coupled pipeline (YADE,
exchange, OpenFOAM).

At terminal velocity the drag balances the submerged weight:
    V_p k(eps_p, Re_p) w = (rho_p - rho_f) V_p g,   Re_p = eps_f rho_f d w / mu_f,
with w the slip (particle velocity minus the fluid velocity it sees; the solver's cell
velocity carries the particle's own wake, so the slip and not the particle's velocity is
what the law fixes). The test solves this for w with the chosen law and the sphere's eps_p
in its cell, and compares: within 3 %. In the Stokes regime (Re_p << 1) the result must also
be Stokes' w = (rho_p - rho_f) g d^2 / (18 mu_f), within those 3 % plus what Koch-Hill's
F0(eps_p) = 1 + 3 sqrt(eps_p / 2) + ... adds at this sphere's eps_p = 8e-5 (1.8 %).
"""
import dataclasses
import os

import numpy as np
import pytest

pytest.importorskip("yade")

import fluid
from base.debris import Debris, LooseSphere
from base.fluid import FluidSpec, Phase
from base.geometry import Channel
from base.scene import TANK_FACES, Coupling, RunControl, Scene, Walls
from coupling.drag import drag_law, koch_hill_f0
from sim.build import build

if not fluid.solver_built():
    pytestmark = pytest.mark.skipif(not os.environ.get("CI"), reason="solver not built (make setup)")

D = 0.008
RHO_P = 2500.0
G = 9.81


def predicted_slip(law, mu, rho_f, eps_p):
    fn = drag_law(law)
    lo, hi = 1e-9, 10.0
    for _ in range(200):                      # bisection on the force balance
        w = 0.5 * (lo + hi)
        re = (1 - eps_p) * rho_f * D * w / mu
        drag_per_volume = fn(eps_p, re, mu, D) * w
        if drag_per_volume > (RHO_P - rho_f) * G:
            hi = w
        else:
            lo = w
    return 0.5 * (lo + hi)


def settle(mu, sim_time_s, tmp_path, law="koch_hill", interval_steps=20):
    from yade import O
    # a tank (closed at F3 too) of liquid up to 0.75 m over its whole length, air above: the
    # atmosphere patch must see air (its p_rgh = 0 is the air's hydrostatics)
    ch = Channel(length_m=0.6, width_m=0.3, height_m=0.9, slope_deg=0.0, block_length_m=0.6,
                 block_height_m=0.75, barrier_x_m=0.6)
    spec = FluidSpec(water=Phase("water", 1000.0, mu), cell_size_m=0.15)
    scene = Scene.in_channel(ch, name="settling",
                             debris=Debris(spheres=(LooseSphere((0.3, 0.6, 0.15), D / 2),),
                                           max_impact_speed_m_s=0.5),
                             walls=Walls(faces=TANK_FACES), fluid=spec,
                             coupling=Coupling(interval_steps=interval_steps, drag=law),
                             run=RunControl(end_time_s=sim_time_s))
    scene = dataclasses.replace(scene, outputs=dataclasses.replace(scene.outputs, h5_path=str(tmp_path / "s.h5")))
    built = build(scene)
    c = built.coupling
    O.run(int(sim_time_s / O.dt), True)
    assert c.error is None, c.error
    ex = c.last
    slip = ex.u_f_seen_m_s[0, 1] - O.bodies[int(built.debris.ids[0])].state.vel[1]
    c.stop()
    built.writer.close()
    return slip, float(ex.eps_p[0])


def test_stokes_regime_terminal_slip(tmp_path):
    mu = 10.0
    tau = RHO_P * D**2 / (18 * mu)
    slip, eps_p = settle(mu, 12 * tau, tmp_path)
    stokes = (RHO_P - 1000.0) * G * D**2 / (18 * mu)
    assert (1000.0 * D * stokes / mu) < 0.01
    assert abs(slip / predicted_slip("koch_hill", mu, 1000.0, eps_p) - 1) < 0.03
    f0 = float(koch_hill_f0(eps_p))
    assert abs(slip / stokes - 1) < 0.03 + (f0 - 1)


def test_intermediate_reynolds_terminal_slip(tmp_path):
    mu = 0.05
    w = predicted_slip("koch_hill", mu, 1000.0, 8e-5)
    re = 1000.0 * D * w / mu
    assert 10 < re < 200
    tau = RHO_P / ((RHO_P - 1000.0) * G) * w   # time to reach w at the submerged weight
    slip, eps_p = settle(mu, 8 * tau, tmp_path, interval_steps=100)
    assert abs(slip / predicted_slip("koch_hill", mu, 1000.0, eps_p) - 1) < 0.03


def start_in_tank(rho_p, mu, tmp_path, sim_time_s):
    """A grain released at rest in a tank of still liquid, on 0.05 m cells: at 0.15 m cells
    VOF's parasitic currents (interFoam's too: 0.12 m/s in the water after 0.5 s) would move
    the liquid more than the grain's own physics does."""
    from yade import O
    from base.materials import ContactMaterial
    ch = Channel(length_m=0.6, width_m=0.3, height_m=0.9, slope_deg=0.0, block_length_m=0.6,
                 block_height_m=0.75, barrier_x_m=0.6)
    spec = FluidSpec(water=Phase("water", 1000.0, mu), cell_size_m=0.05)
    scene = Scene.in_channel(ch, name="tank",
                             debris=Debris(spheres=(LooseSphere((0.3, 0.6, 0.15), D / 2),),
                                           material=ContactMaterial(density_kg_m3=rho_p),
                                           max_impact_speed_m_s=0.5),
                             walls=Walls(faces=TANK_FACES), fluid=spec,
                             coupling=Coupling(interval_steps=20),
                             run=RunControl(end_time_s=sim_time_s))
    scene = dataclasses.replace(scene, outputs=dataclasses.replace(scene.outputs, h5_path=str(tmp_path / "t.h5")))
    built = build(scene)
    body = O.bodies[int(built.debris.ids[0])]
    return built, body


def test_particle_of_the_fluid_density_stays_suspended(tmp_path):
    from yade import O
    built, body = start_in_tank(1000.0, 1e-3, tmp_path, 0.25)
    O.run(int(0.25 / O.dt), True)
    assert built.coupling.error is None
    # free fall over 0.25 s would reach g t = 2.5 m/s; the buoyancy cancels the weight exactly
    # (archimedes with the cell's mixture density, alpha = 1 there)
    assert np.linalg.norm(body.state.vel) < 1e-4 * G * 0.25
    built.coupling.stop()
    built.writer.close()


def test_denser_particle_starts_sinking_at_the_reduced_gravity(tmp_path):
    from yade import O
    rho_p = 2500.0
    built, body = start_in_tank(rho_p, 1e-3, tmp_path, 0.01)
    steps = int(0.002 / O.dt)
    O.run(steps, True)
    t = O.time
    a = body.state.vel[1] / t
    # in water the drag at these speeds (|v| < 0.02 m/s) is below 1e-3 of the weight
    expected = -G * (1 - 1000.0 / rho_p)
    assert abs(a / expected - 1) < 0.01
    built.coupling.stop()
    built.writer.close()
