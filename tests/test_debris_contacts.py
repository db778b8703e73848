"""Tier 2: single grains in the channel against theory (SPEC "DEM").

- Rolling without slip down the bed at theta: a = (5/7) g sin(theta) (solid sphere, Coulomb
  friction enough: mu >= (2/7) tan(theta)).
- Drop on the bed: rebound speed / impact speed = the debris-wall restitution that
  MatchMaker gives the pair (Mindlin's damping is built from it).
- Strike on a fixed barrier node at e -> 1: peak force = the undamped Hertz impact's
  (4/3) E* sqrt(R*) d^(3/2) with (8/15) E* sqrt(R*) d^(5/2) = m v^2 / 2.
- Mass accounting: grains leaving through F3 and F4 are removed and counted; none leaves
  through a wall; with F3 closed ("end") a grain thrown at it comes back.
"""
import math

import numpy as np
import pytest

pytest.importorskip("yade")

from base.debris import Debris, LooseSphere
from base.geometry import Channel
from base.materials import DEBRIS, WALL, ContactMaterial, NodeMaterial
from base.scene import TANK_FACES, Barrier, RunControl, Scene, Walls
from sim.build import build
from sim.contacts import effective_modulus, hertz_peak

R = 0.04


def channel_scene(slope_deg, spheres, faces=("bed",), debris_material=DEBRIS, **kw):
    ch = Channel(slope_deg=slope_deg)
    return Scene.in_channel(ch, debris=Debris(spheres=tuple(spheres), material=debris_material,
                                              max_impact_speed_m_s=kw.pop("v_max", 2.0)),
                            walls=Walls(faces=faces), run=RunControl(end_time_s=1.0, **kw))


def test_sphere_rolls_down_the_bed_at_five_sevenths_g_sin_theta():
    from yade import O
    theta = 20.0
    built = build(channel_scene(theta, [LooseSphere((1.0, R, 0.6), R)]))
    body = O.bodies[int(built.debris.ids[0])]
    O.run(int(0.05 / O.dt), True)          # settle onto the bed; damping kills the bounce
    t0, v0 = O.time, body.state.vel[0]
    O.run(int(0.2 / O.dt), True)
    a = (body.state.vel[0] - v0) / (O.time - t0)
    expected = 5.0 / 7.0 * 9.81 * math.sin(math.radians(theta))
    assert abs(a / expected - 1) < 0.01
    # rolling, not sliding: contact-point velocity ~ 0
    slip = body.state.vel[0] - body.state.angVel[2] * -R
    assert abs(slip) < 0.01 * abs(body.state.vel[0])


def test_drop_rebounds_with_the_pair_restitution():
    from yade import O
    speed = 1.0
    built = build(channel_scene(0.0, [LooseSphere((1.0, R * 1.001, 0.6), R, (0.0, -speed, 0.0))]))
    body = O.bodies[int(built.debris.ids[0])]
    v_in = None
    for _ in range(200000):
        O.step()
        touching = body.state.pos[1] < R
        if touching and v_in is None:
            v_in = -body.state.vel[1]
        if v_in is not None and not touching and body.state.vel[1] > 0:
            break
    v_out = body.state.vel[1]
    assert abs(v_out / v_in / WALL.restitution - 1) < 0.03


def test_strike_on_a_node_gives_the_hertz_peak_force():
    from yade import O
    speed = 0.1
    node = NodeMaterial(restitution=1.0)
    debris_mat = ContactMaterial(restitution=1.0)
    barrier = Barrier(barrier_type="chain", node=node,
                      net_params=(("node_count", 2), ("spacing_m", 0.02), ("x0_m", 3.0),
                                  ("y0_m", 0.5), ("anchor_edges", ("left", "right"))))
    ch = Channel(slope_deg=0.0)
    scene = Scene(name="strike", gravity_m_s2=(0.0, 0.0, 0.0), barrier=barrier,
                  debris=Debris(spheres=(LooseSphere((3.0 - R - node.radius_m - 1e-4, 0.5, 0.0), R,
                                                     (speed, 0.0, 0.0)),),
                                material=debris_mat, max_impact_speed_m_s=speed),
                  run=RunControl(end_time_s=1.0, dt_safety=0.05))
    built = build(scene)
    node_id = int(built.placed.body_ids[0])
    peak = 0.0
    for _ in range(400000):
        O.step()
        inter = [i for i in O.bodies[node_id].intrs() if i.isReal and type(i.phys).__name__ == "MindlinPhys"]
        if inter:
            peak = max(peak, inter[0].phys.normalForce.norm())
        elif peak > 0:
            break
    m = debris_mat.density_kg_m3 * 4 / 3 * math.pi * R**3
    r_eff = R * node.radius_m / (R + node.radius_m)
    e_eff = effective_modulus(debris_mat.young_Pa, debris_mat.poisson, node.young_Pa, node.poisson)
    _, f_peak = hertz_peak(m, r_eff, e_eff, speed)   # the node is fixed: m* = m
    assert abs(peak / f_peak - 1) < 0.05


def test_a_grain_sliding_on_a_node_feels_coulomb_friction():
    """Nodes are frictional to debris (SPEC: mu = 0.7), bonds are not: a grain pressed onto a
    fixed node and then dragged across it slides with |F_s| = mu |F_n| (Mindlin's cap with
    the pair's smaller friction coefficient), whatever the bonds' shear limit."""
    from yade import O
    node = NodeMaterial()
    barrier = Barrier(barrier_type="chain", node=node,
                      net_params=(("node_count", 2), ("spacing_m", 0.02), ("x0_m", 3.0),
                                  ("y0_m", 0.5), ("anchor_edges", ("left", "right"))))
    scene = Scene(name="slide", gravity_m_s2=(0.0, 0.0, 0.0), barrier=barrier,
                  debris=Debris(spheres=(LooseSphere((3.0 - R - node.radius_m - 1e-5, 0.5, 0.0), R),),
                                max_impact_speed_m_s=1.0),
                  run=RunControl(end_time_s=1.0))
    built = build(scene)
    grain = O.bodies[int(built.debris.ids[0])].state
    grain.blockedDOFs = "xyzXYZ"
    grain.vel = (1e-2, 0.0, 0.0)                  # press 1e-4 m into the node
    O.run(int(round(1.1e-4 / (1e-2 * O.dt))), True)
    grain.vel = (0.0, 1e-2, 0.0)                  # then drag it across
    O.run(2000, True)
    contact = [i for i in O.bodies[int(built.placed.body_ids[0])].intrs()
               if i.isReal and type(i.phys).__name__ == "MindlinPhys"][0]
    f_n, f_s = contact.phys.normalForce.norm(), contact.phys.shearForce.norm()
    assert f_n > 0
    mu = min(DEBRIS.friction_coefficient, node.friction_coefficient)
    assert abs(f_s / (mu * f_n) - 1) < 1e-6


def test_grains_leave_through_open_faces_only_and_mass_is_accounted():
    from yade import O
    spheres = [LooseSphere((8.8, 0.5, 0.6), R, (5.0, 0.0, 0.0)),      # out through F3
               LooseSphere((4.0, 1.8, 0.6), R, (0.0, 8.0, 0.0)),      # out through F4
               LooseSphere((0.3, 0.5, 0.6), R, (-3.0, 0.0, 0.0)),     # into the left wall
               LooseSphere((4.0, 0.5, 0.2), R, (0.0, 0.0, -3.0)),     # into a side wall
               LooseSphere((4.0, 0.3, 0.6), R, (0.0, -3.0, 0.0))]     # into the bed
    scene = channel_scene(0.0, spheres, faces=("bed", "left", "side_near", "side_far"), v_max=10.0)
    built = build(scene)
    acc = built.debris
    total = acc.initial_mass_kg
    for _ in range(40):
        O.run(int(0.01 / O.dt), True)
        retained, in_flight, passed = acc.split()
        assert math.isclose(retained + in_flight + passed, total, rel_tol=1e-12)
    assert acc.passed_count == {"F3": 1, "F4": 1}
    idx, pos = acc.positions()
    assert len(idx) == 3
    assert np.all(pos[:, 0] > 0) and np.all(pos[:, 1] > 0)
    assert np.all((pos[:, 2] > 0) & (pos[:, 2] < scene.channel.width_m))


def test_a_closed_end_turns_a_grain_back_and_lets_none_pass():
    """With the "end" wall (TANK_FACES) F3 is a wall like the others: the grain that left
    through it above comes back up the channel, at the pair's restitution, and nothing passes."""
    from yade import O
    speed = 5.0
    scene = channel_scene(0.0, [LooseSphere((8.8, 0.5, 0.6), R, (speed, 0.0, 0.0))], faces=TANK_FACES,
                          v_max=10.0)
    built = build(scene)
    body = O.bodies[int(built.debris.ids[0])]
    O.run(int(0.1 / O.dt), True)
    assert built.debris.passed_count == {"F3": 0, "F4": 0} and built.debris.passed_mass_kg == 0.0
    assert body.state.pos[0] < scene.channel.length_m - R
    assert abs(-body.state.vel[0] / speed / WALL.restitution - 1) < 0.03
