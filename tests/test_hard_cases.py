"""Tier 2: hard cases stay numerically stable (issue "hard cases"), each a short scene.

Every case asserts no NaN or infinity, a bounded energy (the bound and why are stated), and
its physical outcome."""
import dataclasses
import math
import os
import warnings

import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

import fluid
from base.debris import Debris, LooseSphere
from base.geometry import Channel
from base.materials import ContactMaterial
from base.scene import TANK_FACES, Barrier, RunControl, Scene, Walls
from coupling.porosity import particle_volumes_m3
from sim import debris_impact
from sim.build import build
from sim.run import run

needs_solver = pytest.mark.skipif(not fluid.solver_built() and not os.environ.get("CI"),
                                  reason="solver not built (make setup)")


def finite_series(path):
    with h5py.File(path) as f:
        for group in f["series"]:
            for name in f["series"][group]:
                assert np.all(np.isfinite(f["series"][group][name][:])), f"{group}/{name}"


@pytest.mark.parametrize("sideways_m_s,dt_safety", [(0.0, 0.5), (0.5, 0.3)])
def test_elastic_bounces_with_e_1_keep_their_energy(sideways_m_s, dt_safety):
    """A sphere bouncing on the bed with e = 1 and no damping anywhere (Mindlin's viscous
    terms are zero at e = 1, Newton's damping off). Straight down at the default dt_safety
    0.5: kinetic + potential energy after 10 bounces within 0.5 % of the start. Oblique (0.5
    m/s sideways: each impact slides, sticks and spins the sphere) at 0.3, the factor the
    README gives near-elastic scenes: friction can only take energy away, so it never rises
    above the start by more than those 0.5 %. The leap-frog integrator is symplectic: its
    energy error oscillates with the step (relative O((omega dt)^2) in a contact) instead of
    accumulating while every mode of the contact, the tangential one with rotation too, is
    resolved; the stick-slip switches are not smooth, so oblique impacts need the smaller
    factor (the README gives the measured drifts)."""
    from yade import O
    r = 0.04
    ch = Channel(slope_deg=0.0)
    elastic = ContactMaterial(restitution=1.0)
    wall = ContactMaterial(young_Pa=700e9, restitution=1.0)
    scene = Scene.in_channel(ch, debris=Debris(spheres=(LooseSphere((1.0, 0.5, 0.6), r, (sideways_m_s, 0.0, 0.0)),),
                                              material=elastic, max_impact_speed_m_s=4.0),
                             walls=Walls(faces=("bed",), material=wall),
                             run=RunControl(end_time_s=10.0, watchdog_interval_steps=0, dt_safety=dt_safety))
    built = build(scene)
    body = O.bodies[int(built.debris.ids[0])]
    g = 9.81

    def energy():
        st = body.state
        return (0.5 * st.mass * st.vel.squaredNorm() + 0.5 * st.inertia[0] * st.angVel.squaredNorm()
                + st.mass * g * (st.pos[1] - r))

    e0 = energy()
    after = []                              # the energy as each bounce leaves the bed
    was_falling = True
    while len(after) < 10 and O.time < 10.0:
        if body.state.pos[1] > 1.25 * r:    # in flight: 100 steps fall less than r / 4
            O.run(100, True)
            continue
        O.step()
        rising = body.state.vel[1] > 0
        if was_falling and rising:          # a bounce: the vertical velocity turns upward
            while body.state.pos[1] < r:    # out of the contact: no elastic energy stored
                O.step()
            after.append(energy() / e0 - 1)
        was_falling = not rising
    assert len(after) == 10 and math.isfinite(body.state.pos[1])
    if sideways_m_s == 0:
        assert abs(after[-1]) < 5e-3
    else:
        assert max(after) < 5e-3


def resting_sphere_on_the_bed(max_impact_speed_m_s, dt_safety=0.5):
    """A sphere (e = 1, no damping anywhere) placed at its static overlap on the bed; returns
    the built scene, the body, its contact and YADE's tangent k_n, k_s there."""
    from yade import O
    r, g = 0.04, 9.81
    scene = Scene.in_channel(Channel(slope_deg=0.0),
                             debris=Debris(spheres=(LooseSphere((1.0, r - 1e-6, 0.6), r),),
                                           material=ContactMaterial(restitution=1.0),
                                           max_impact_speed_m_s=max_impact_speed_m_s),
                             walls=Walls(faces=("bed",), material=ContactMaterial(young_Pa=700e9, restitution=1.0)),
                             run=RunControl(end_time_s=10.0, watchdog_interval_steps=0, dt_safety=dt_safety))
    built = build(scene)
    body = O.bodies[int(built.debris.ids[0])]
    dt = O.dt
    O.dt = 1e-9
    O.step()                                # the contact and its Hertz coefficients
    contact = [i for i in body.intrs() if i.isReal][0]
    overlap = (body.state.mass * g / contact.phys.kno) ** (2 / 3)    # F = k_no d^1.5 = m g
    body.state.pos, body.state.vel = (1.0, r - overlap, 0.6), (0.0, 0.0, 0.0)
    O.step()
    O.dt = dt
    k_n = 1.5 * contact.phys.kno * math.sqrt(overlap)
    k_s = contact.phys.kso * math.sqrt(overlap)
    return built, body, contact, k_n, k_s


def nudged_slip_growth(body, steps=2000, nudge_m_s=1e-5):
    """Largest sideways speed over ``steps`` steps after a sideways nudge, over the nudge."""
    from yade import O
    body.state.vel = (nudge_m_s, 0.0, 0.0)
    peak = 0.0
    for _ in range(steps):
        O.step()
        peak = max(peak, abs(body.state.vel[0]))
    return peak / nudge_m_s


def test_tangential_mode_with_rotation_bounds_the_contact_step():
    """A sphere resting on the bed (e = 1), nudged sideways, rocks on its contact: the slip
    u + R phi stretches the shear spring k_s, so omega_t^2 = k_s (1/m + R^2/J) = 3.5 k_s / m,
    against omega_n^2 = k_n / m for the normal mode (k_s / k_n = 0.82: omega_t = 1.7 omega_n).
    Leap-frog keeps a mode of omega dt < 2 bounded, its speed within 1/sqrt(1 - (omega dt/2)^2)
    of its start, and lets one above grow each step. The scene's speed bound is set so that
    the contact bound sees the resting normal stiffness: its automatic step (dt_safety 0.99)
    must keep the rocking bounded; a step from the normal mode alone would not."""
    from yade import O
    from base.materials import DEBRIS
    from sim.contacts import effective_modulus
    r, m = 0.04, DEBRIS.density_kg_m3 * 4 / 3 * math.pi * 0.04**3
    built, body, contact, k_n, k_s = resting_sphere_on_the_bed(1.0)
    omega_t = math.sqrt(3.5 * k_s / body.state.mass)
    bound_at_095 = 1 / math.sqrt(1 - 0.95**2)
    for factor in (0.95, 1.05):                  # either side of the mode's limit 2 / omega_t
        built, body, contact, k_n, k_s = resting_sphere_on_the_bed(1.0)
        O.dt = factor * 2 / omega_t
        growth = nudged_slip_growth(body)
        assert (growth <= bound_at_095) == (factor < 1), (factor, growth)
    # the speed whose peak overlap on the bed gives the bound this resting k_n (Hertz: k_n =
    # 2 E* sqrt(R d), (8/15) E* sqrt(R) d^2.5 = m v^2 / 2, R the sphere's radius for a wall)
    e_eff = effective_modulus(DEBRIS.young_Pa, DEBRIS.poisson, 700e9, DEBRIS.poisson)
    peak = k_n**2 / (4 * e_eff**2 * r)
    speed = math.sqrt(16 / 15 * e_eff * math.sqrt(r) * peak**2.5 / m)
    built, body, contact, k_n, k_s = resting_sphere_on_the_bed(speed, dt_safety=0.99)
    assert built.dt_s <= 0.99 * 2 / omega_t * (1 + 1e-9)
    assert nudged_slip_growth(body) <= 1 / math.sqrt(1 - (built.dt_s * omega_t / 2)**2)


def chain_omega_max(n_bonds, length_m, k_n, k_s, k_b, k_t, mass_kg, inertia_kg_m2):
    """Exact fastest mode of a straight chain clamped at its first node, from its stiffness
    matrix written here: per bond, axial 1/2 k_n (u_j - u_i)^2, twist 1/2 k_t (psi_j - psi_i)^2,
    and in each bending plane 1/2 k_s (w_j - w_i - a (phi_i + phi_j))^2 + 1/2 k_b (phi_j -
    phi_i)^2 with a = L/2 (the shear at the bond's mid-point; both planes alike)."""
    a, n = length_m / 2, n_bonds + 1
    k_bend_plane = np.zeros((2 * n, 2 * n))     # (w, phi) per node
    k_axial, k_twist = np.zeros((n, n)), np.zeros((n, n))
    for i in range(n_bonds):
        j = i + 1
        g = np.zeros(2 * n)
        g[[2 * i, 2 * j, 2 * i + 1, 2 * j + 1]] = -1, 1, -a, -a
        h = np.zeros(2 * n)
        h[[2 * i + 1, 2 * j + 1]] = -1, 1
        k_bend_plane += k_s * np.outer(g, g) + k_b * np.outer(h, h)
        d = np.zeros(n)
        d[[i, j]] = -1, 1
        k_axial += k_n * np.outer(d, d)
        k_twist += k_t * np.outer(d, d)
    inv_sqrt_m = np.tile([1 / np.sqrt(mass_kg), 1 / np.sqrt(inertia_kg_m2)], n)[2:]
    bend = k_bend_plane[2:, 2:] * np.outer(inv_sqrt_m, inv_sqrt_m)
    return np.sqrt(max(np.linalg.eigvalsh(bend).max(), np.linalg.eigvalsh(k_axial[1:, 1:]).max() / mass_kg,
                       np.linalg.eigvalsh(k_twist[1:, 1:]).max() / inertia_kg_m2))


@pytest.mark.parametrize("shear_to_normal,length_m,inertia_scale",
                         [(1.0, 0.02, 1.0), (0.5, 0.05, 1.0), (2.0, 0.012, 1.0), (0.2, 0.2, 1.0),
                          (1.0, 0.02, 8.0)])
def test_bond_step_bound_covers_the_shear_rotation_coupling(shear_to_normal, length_m, inertia_scale):
    """The bonds' Gershgorin bound (``sim.timestep``) never exceeds the exact limit 2/omega_max
    of a chain whose shear couples translation and rotation, and YADE's bond law is that
    chain: undamped, a chain nudged at 0.97 of the exact limit stays bounded, at 1.03 it
    grows (so the coupling the bound covers is the one the law has). With the nodes'
    rotational inertia scaled (``Barrier.node_inertia_scale``) the exact limit is the scaled
    chain's: the scene's nodes carry the scaled inertia and the built step's bound follows."""
    from yade import O
    from base.materials import BondProperties
    from barrier_builders.parallel_bond import stiffnesses
    from sim.timestep import bond_critical_dt
    n_bonds, radius = 5, 0.005
    props = BondProperties(shear_to_normal=shear_to_normal, sigma_c_Pa=np.inf, tau_c_Pa=np.inf)
    k = stiffnesses(props, radius)
    mass = 5300 * 4 / 3 * math.pi * radius**3
    inertia = inertia_scale * 0.4 * mass * radius**2
    exact_dt = 2 / chain_omega_max(n_bonds, length_m, *k, mass, inertia)
    free = np.arange(n_bonds + 1) > 0
    bonds = [(i, i + 1) for i in range(n_bonds)]
    bound_dt = bond_critical_dt(np.full(n_bonds + 1, mass), np.full(n_bonds + 1, inertia), bonds,
                                *k, np.full(n_bonds, length_m), free=free)
    assert bound_dt <= exact_dt
    for factor in (0.97, 1.03):
        scene = Scene(name="chain", gravity_m_s2=(0.0, 0.0, 0.0),
                      barrier=Barrier(barrier_type="chain", single_wire=props, node_inertia_scale=inertia_scale,
                                      net_params=(("node_count", n_bonds + 1), ("spacing_m", length_m))),
                      run=RunControl(end_time_s=1.0, dt_s=factor * exact_dt, force_dt=True,
                                     watchdog_interval_steps=0))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # the forced step above the bound
            built = build(scene)
        assert built.dt_limit_s == pytest.approx(bound_dt, rel=1e-9)
        tip = O.bodies[int(built.placed.body_ids[-1])].state
        tip.vel, tip.angVel = (1e-6, 1e-6, 1e-6), (1e-4, 1e-4, 1e-4)
        kick_J = 0.5 * mass * tip.vel.squaredNorm() + 0.5 * inertia * tip.angVel.squaredNorm()
        # leap-frog's invariant is the kick's energy; the kinetic energy stays within
        # 1 / (1 - (omega dt / 2)^2) of it, so no node outruns this while stable
        bounded_m_s = math.sqrt(2 * kick_J / (mass * (1 - 0.97**2)))
        O.run(3000, True)
        speed = max(O.bodies[int(i)].state.vel.norm() for i in built.placed.body_ids)
        assert (speed <= bounded_m_s) == (factor < 1), (factor, speed, bounded_m_s)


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
    """The paper's densest debris (phi = 0.6041, as packed in the study preset's block) in
    water, on cells (0.075 m) smaller than the big grains (0.08 m), with the floor of eps_f
    raised to 0.3 so that the densest cells (divided porosity) are clamped: the clamp is counted, the drag stays finite, and the block slides without
    blowing up: kinetic energy below the potential energy of the block's fall to the bed
    (m g H1) plus its slide down the slope at g sin(theta) for the run's 0.2 s."""
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["study"], "preset": "study",
              "out_dir": str(tmp_path), "fluid": "mixture", "solid_fraction": 0.6041,
              "cell_size_m": 0.075, "coupling_interval_steps": 20, "end_time_s": 0.2}
    scene = debris_impact.scene_from_params(params)
    scene = dataclasses.replace(scene, fluid=dataclasses.replace(scene.fluid, eps_f_min=0.3))
    built = build(scene)
    run(built, progress=False)
    finite_series(scene.outputs.h5_path)
    with h5py.File(scene.outputs.h5_path) as f:
        ke = f["series/debris/kinetic_energy_J"][:, 0]
        mass = f["series/debris"].attrs["initial_mass_kg"]
        clamped = f["series/fluid/clamped_cells"][:, 0]
    assert clamped.max() > 0
    assert np.all(np.isfinite(built.coupling.last.drag_N))
    theta = math.radians(scene.channel.slope_deg)
    v_slide = 9.81 * math.sin(theta) * scene.run.end_time_s
    assert ke.max() < mass * (9.81 * scene.channel.block_height_m + 0.5 * v_slide ** 2)


def released_energy_bound_J(scene, built):
    """Kinetic energy at the start plus the most potential energy the run can release: every
    grain from the block's top to the bed and the channel's whole length down the slope,
    every node from the barrier's top likewise (all energy the scene is given)."""
    from yade import O, utils
    ch = scene.channel
    th = math.radians(ch.slope_deg)
    m_debris = float(built.debris.masses.sum())
    m_nodes = sum(O.bodies[int(i)].state.mass for i in built.placed.body_ids)
    top_m = max(ch.block_height_m, float(built.placed.net.nodes[:, 1].max()))
    drop_m = ch.length_m * math.sin(th) + top_m * math.cos(th)
    return utils.kineticEnergy() + (m_debris + m_nodes) * 9.81 * drop_m


def test_stiff_cables_hold_a_debris_impact_at_the_automatic_step(tmp_path):
    """Barrier III at the test preset with Group III's cable stiffness, 8e11 N/m3 (1000 x the
    default cable, which is 4 x the single wire), the block launched at 4 m/s so that it hits
    the net at 0.18 s (the step is 30 x shorter than with default cables: 0.25 s is 730,000
    steps).
    - Time step: the Gershgorin bound (sim.timestep) at a cable node scales as
      sqrt(m / sum k); its cable bonds (C = 2 x 4 single-wire units at the default) and its
      net bonds (M: 3 bonds of at most 2 units) add up, so the ratio of the limits with stiff
      and default cables is sqrt((M + C) / (M + 1000 C)), between sqrt(1/1000) and
      sqrt(1.75/1000). The cables set the step: dt = dt_safety x the barrier's limit.
    - Energy: the total kinetic energy never exceeds the start's plus all the potential
      energy the run can release (released_energy_bound_J). No margin: leap-frog's energy
      error does not accumulate and the contacts (e = 0.7, mu = 0.7) dissipate; growth beyond
      the bound is an instability.
    - The net holds: no cable bond breaks, retained fraction > 0.95 (grains overtopping the
      0.3 m net are the rest), and an intact cable bond is stretched by less than sigma_c /
      k_n = 0.5 mm (its tension breaking point)."""
    from yade import O
    from barrier_builders.net import COMPONENTS
    from base.materials import BondProperties
    from sim.build import barrier_dt_limit
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "barrier_type": "III", "initial_speed_m_s": 4.0,
              "end_time_s": 0.25}
    scene = debris_impact.scene_from_params(params)
    no_file = dataclasses.replace(scene, outputs=dataclasses.replace(scene.outputs, h5_path=""))
    default_limit_s = barrier_dt_limit(build(no_file).placed)
    stiff = BondProperties(k_n_per_area_N_m3=8e11, sigma_c_Pa=4e8, tau_c_Pa=4e8)
    scene = dataclasses.replace(scene, barrier=dataclasses.replace(scene.barrier, cable=stiff))
    built = build(scene)
    limit_s = barrier_dt_limit(built.placed)
    assert built.dt_s == pytest.approx(scene.run.dt_safety * limit_s, rel=1e-12)
    ratio = limit_s / default_limit_s / math.sqrt(8e8 / 8e11)
    assert 1.0 <= ratio <= math.sqrt(1.75)
    bound = released_energy_bound_J(scene, built)
    run(built, progress=False)
    finite_series(scene.outputs.h5_path)
    with h5py.File(scene.outputs.h5_path) as f:
        ke = f["series/energy/kinetic_energy_J"][:, 0]
        retained = f["series/debris/retained_fraction"][-1, 0]
        log = f["tables/break_log"][:]
    assert ke.max() < bound
    assert not np.any(log[:, 3] == COMPONENTS.index("cable"))
    assert retained > 0.95
    placed = built.placed
    cable = np.flatnonzero(placed.cable_id >= 0)
    ends = np.array([[tuple(O.bodies[int(i)].state.pos) for i in pair]
                     for pair in placed.bond_body_ids[cable]])
    stretch = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1) - placed.initial_length_m[cable]
    assert np.all(np.isfinite(stretch))
    assert stretch.max() < stiff.sigma_c_Pa / stiff.k_n_per_area_N_m3


def test_fast_impact_on_a_weak_net_breaks_it_and_lets_the_debris_through(tmp_path):
    """The test-preset block launched at 10 m/s onto a net 100 x weaker than Table 3's
    (1 MPa). max_impact_speed_m_s 12 covers the launch plus what the slope adds before the
    net (sqrt(10^2 + 2 g sin(35 deg) 1.2 m) = 10.7 m/s). A breakage cascade: more than a
    quarter of the bonds break; the break log has each bond once, non-decreasing times and
    valid criteria, and its length is the series' final broken_bonds (which never
    decreases); freed grains pass F3; retained + in flight + passed = the initial mass at
    every report (each grain counted once: to rounding); the kinetic energy stays below the
    start's plus all the potential energy the run can release (released_energy_bound_J)."""
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "bond_strength_Pa": 1e6, "initial_speed_m_s": 10.0,
              "max_impact_speed_m_s": 12.0, "end_time_s": 0.35}
    scene = debris_impact.scene_from_params(params)
    built = build(scene)
    bound = released_energy_bound_J(scene, built)
    run(built, progress=False)
    finite_series(scene.outputs.h5_path)
    with h5py.File(scene.outputs.h5_path) as f:
        log = f["tables/break_log"][:]
        criteria = f["tables/break_log"].attrs["criteria"].split(",")
        broken = f["series/bonds/broken_bonds"][:, 0]
        ke = f["series/energy/kinetic_energy_J"][:, 0]
        d = f["series/debris"]
        mass = d.attrs["initial_mass_kg"]
        passed = d["passed_mass_kg"][:, 0]
        total = d["retained_mass_kg"][:, 0] + d["in_flight_mass_kg"][:, 0] + passed
    assert len(log) > 0.25 * len(built.placed.bond_body_ids)
    assert len(np.unique(log[:, 2])) == len(log)
    assert np.all(np.diff(log[:, 0]) >= 0)
    assert set(log[:, 8].astype(int)) <= set(range(len(criteria)))
    assert np.all(np.diff(broken) >= 0) and broken[-1] == len(log)
    assert passed[-1] > 0 and built.debris.passed_count["F3"] > 0
    np.testing.assert_allclose(total, mass, rtol=1e-12)
    assert ke.max() < bound


@needs_solver
def test_grains_leaving_every_open_face_and_the_fluid_mesh_stay_accounted(tmp_path):
    """The coupled test-preset scene (fluid 'mixture') plus three loose grains: one thrown
    out through F3 (x = L), one up through F4 (y = H), one starting above F4. The fluid mesh
    is the channel's box, so each is outside it and still in the DEM until the removal check
    (every 2000 steps here, about 20 ms: reports every 5 ms see them outside). At every exchange a grain whose centre is
    outside the mesh gets exactly zero drag and buoyancy (and zero held force), is counted
    in n_outside, and every exchanged field stays finite; the three leave as passed mass
    (F3: 1, F4: 2) and retained + in flight + passed = the initial mass at every report, to
    rounding. Energy: the kinetic energy stays below the start's plus all the potential
    energy the run can release (released_energy_bound_J); the fluid only takes energy from
    the grains here (drag against still water and air) apart from the water's own fall,
    whose energy, rho_w g (L sin(theta) + H1 cos(theta)) per unit volume of the block's
    pores, is added."""
    from yade import O
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "fluid": "mixture", "end_time_s": 0.06}
    scene = debris_impact.scene_from_params(params)
    ch = scene.channel
    r = 0.02
    loose = (LooseSphere((ch.length_m - 0.03, 0.1, 0.16), r, (5.0, 0.0, 0.0)),    # out at F3
             LooseSphere((1.8, ch.height_m - 0.05, 0.16), r, (0.0, 5.0, 0.0)),    # out at F4
             LooseSphere((2.0, ch.height_m + 0.05, 0.16), r, (0.0, 1.0, 0.0)))    # above F4
    scene = dataclasses.replace(scene, debris=dataclasses.replace(scene.debris, spheres=loose,
                                                                  removal_interval_s=0.02))
    built = build(scene)
    c = built.coupling
    assert c.mesh.size_m == (ch.length_m, ch.height_m, ch.width_m)
    grains_m3 = built.debris.masses.sum() / scene.debris.material.density_kg_m3
    water_m3 = ch.block_length_m * ch.block_height_m * ch.width_m - grains_m3
    th = math.radians(ch.slope_deg)
    bound = released_energy_bound_J(scene, built) + 1000.0 * water_m3 * 9.81 * (
        ch.length_m * math.sin(th) + ch.block_height_m * math.cos(th))
    ids = built.debris.ids[-3:]
    outside_at_exchange = 0
    for _ in range(12):
        at = np.array([tuple(O.bodies[int(i)].state.pos) if O.bodies[int(i)] is not None
                       else (np.nan,) * 3 for i in ids])
        O.run(built.coupling_interval_steps, True)      # one exchange, at its first step
        assert c.error is None, c.error
        ex = c.last
        for a in (ex.eps_f, ex.k_sl_kg_m3_s, ex.u_s_m_s, ex.drag_N, ex.buoyancy_N):
            assert np.all(np.isfinite(a))
        assert ex.n_outside == int(np.count_nonzero(~ex.inside))
        assert np.all(ex.drag_N[~ex.inside] == 0) and np.all(ex.buoyancy_N[~ex.inside] == 0)
        for k, i in enumerate(ids):
            row = np.flatnonzero(c.last_ids == i)
            if len(row) and not c.mesh.inside(at[k]):
                assert not ex.inside[row[0]]
                assert tuple(O.forces.permF(int(i))) == (0.0, 0.0, 0.0)
                outside_at_exchange += 1
    assert outside_at_exchange >= 4
    run(built, progress=False)
    assert built.debris.passed_count == {"F3": 1, "F4": 2}
    assert not built.debris.alive[-3:].any()
    finite_series(scene.outputs.h5_path)
    with h5py.File(scene.outputs.h5_path) as f:
        d = f["series/debris"]
        total = sum(d[k][:, 0] for k in ("retained_mass_kg", "in_flight_mass_kg", "passed_mass_kg"))
        np.testing.assert_allclose(total, d.attrs["initial_mass_kg"], rtol=1e-12)
        assert f["series/fluid/bodies_outside_mesh"][:, 0].max() >= 1
        ke = f["series/energy/kinetic_energy_J"][:, 0]
    assert ke.max() < bound


SETTLE_D_M, SETTLE_MAX_SLIP_M_S = 0.02, 0.1


def settling_scene(tmp_path, interval_steps=1, force=False, drag_response="held",
                   fluid_step_within_tau_p=False):
    """A 2 cm grain (2500 kg/m3) released at rest in a tank of liquid of 10 Pa s (Stokes
    regime: terminal slip 3 cm/s, Re_p 0.06), mid-depth in a 0.15 m cell (centre porosity),
    slips up to max_impact_speed_m_s = 0.1 m/s expected."""
    from base.fluid import FluidSpec, Phase
    from base.scene import Coupling
    from base.scene import Outputs
    ch = Channel(length_m=0.6, width_m=0.3, height_m=0.9, slope_deg=0.0, block_length_m=0.6,
                 block_height_m=0.75, barrier_x_m=0.6)
    spec = FluidSpec(water=Phase("water", 1000.0, 10.0), cell_size_m=0.15)
    return Scene.in_channel(ch, name="interval",
                            debris=Debris(spheres=(LooseSphere((0.3, 0.375, 0.15),
                                                               SETTLE_D_M / 2),),
                                          max_impact_speed_m_s=SETTLE_MAX_SLIP_M_S),
                            walls=Walls(faces=TANK_FACES), fluid=spec,
                            coupling=Coupling(interval_steps=interval_steps, porosity="centre",
                                              force_interval=force, drag_response=drag_response,
                                              fluid_step_within_tau_p=fluid_step_within_tau_p),
                            outputs=Outputs(h5_path=str(tmp_path / f"settle{interval_steps}.h5")),
                            run=RunControl(end_time_s=1.0))


def settle_intervals(built, intervals):
    """The grain's vertical velocity change over each of ``intervals`` coupling intervals,
    and its Re_p at each exchange."""
    from yade import O
    body = O.bodies[int(built.debris.ids[0])]
    v, re = [body.state.vel[1]], []
    for _ in range(intervals):
        O.run(built.coupling_interval_steps, True)
        assert built.coupling.error is None, built.coupling.error
        v.append(body.state.vel[1])
        re.append(float(built.coupling.last.re_p[0]))
    built.coupling.stop()
    built.writer.close()
    return np.diff(v), np.array(re)


@needs_solver
def test_longest_coupling_interval_is_stable_and_a_longer_one_refused(tmp_path):
    """The explicit drag over an interval dt_c is a forward-Euler step of the slip:
    perturbations change by r = 1 - dt_c / tau_p per interval (coupling.drag
    .relaxation_time_s), stable up to dt_c = 2 tau_p. The scene takes tau_p at the slips it
    expects (up to max_impact_speed_m_s) and refuses longer intervals. A settling grain in
    the Stokes regime is nearly linear, so its velocity increments over successive
    intervals have the ratio r, tau_p taken at the terminal slip (the middle of successive
    slips, about which they oscillate: the mean Re_p of the exchanges after the first).
    - At the longest allowed interval (with a warning: above tau_p the slip overshoots):
      the increments alternate in sign and shrink, |ratio| < 1, each ratio r within 0.01
      (Koch-Hill's F3 Re_p term varies by 1 % over the oscillation, the fluid in the cell
      moves by 3 % of the slip); tau_p at 0.1 m/s is 1 % shorter than at the terminal
      slip, so r is about -0.98.
    - One step longer: refused at build, naming the parameter, the value and the range.
    - Forced to 1.1 x the longest: the increments grow (|ratio| > 1), as the bound says.
    Energy: the speed stays below twice Stokes' terminal slip (above Koch-Hill's): with
    |r| < 1 the deviation from the terminal slip never exceeds its initial value."""
    from coupling.drag import relaxation_time_s
    from sim.engines.coupling import shortest_relaxation_time_s
    from base.validate import ParameterError
    scene = settling_scene(tmp_path)
    dry = build(dataclasses.replace(scene, fluid=None, coupling=None,
                                    outputs=dataclasses.replace(scene.outputs, h5_path="")))
    dt_s = dry.dt_s
    longest = int(2 * shortest_relaxation_time_s(scene, dry) / dt_s)
    assert longest >= 20
    with pytest.raises(ParameterError, match=rf"coupling.interval_steps={longest + 1}: .*"
                                             rf"allowed range is \[1, {longest}\]"):
        build(settling_scene(tmp_path, longest + 1))
    with pytest.warns(UserWarning, match="relaxation time"):
        built = build(settling_scene(tmp_path, longest))
    eps_p = float(particle_volumes_m3(SETTLE_D_M / 2) / built.coupling.mesh.cell_volume_m3)
    dv, re = settle_intervals(built, 12)
    tau = float(relaxation_time_s(2500.0, SETTLE_D_M, 10.0, "koch_hill", eps_p, re[1:].mean()))
    expected = 1 - longest * dt_s / tau
    assert -1 < expected < -0.95
    ratios = dv[1:] / dv[:-1]
    assert np.all(np.isfinite(dv)) and np.all(np.abs(ratios - expected) < 0.01)
    terminal = (2500.0 - 1000.0) * 9.81 * SETTLE_D_M ** 2 / (18 * 10.0)
    assert np.abs(np.cumsum(dv)).max() < 2 * terminal
    forced = int(1.1 * longest)
    with pytest.warns(UserWarning, match="forced"):
        built = build(settling_scene(tmp_path, forced, force=True))
    dv, _ = settle_intervals(built, 8)
    assert np.all(np.isfinite(dv)) and np.all(np.abs(dv[1:] / dv[:-1]) > 1)


@needs_solver
def test_a_per_step_drag_response_relaxes_a_grain_without_overshoot_past_the_held_limit(tmp_path):
    """``coupling.drag_response`` "per_step": YADE takes -b u off the grain at every step, b
    on the level nearest the drag's slope c_t = m / tau_p (sim.engines.drag_response), and the
    exchange holds F + b u. Over an interval dt_c the deviation from the terminal slip then
    shrinks by f = 1 - (c_t / b)(1 - exp(-b dt_c / m)) (the held residual c_t - b acts on the
    interval's first velocity, b on each step's), here at 1.5x the held drag's refusal limit,
    where held it would grow 2x an interval: the increments keep their sign and the first
    ratio is f within 0.03; the grain ends within 3 % of its terminal slip, as at 1 step."""
    from coupling.drag import relaxation_time_s
    from sim.engines.coupling import shortest_relaxation_time_s
    scene = settling_scene(tmp_path)
    dry = build(dataclasses.replace(scene, fluid=None, coupling=None,
                                    outputs=dataclasses.replace(scene.outputs, h5_path="")))
    steps = int(1.5 * int(2 * shortest_relaxation_time_s(scene, dry) / dry.dt_s))
    built = build(settling_scene(tmp_path, steps, drag_response="per_step"))
    mass = float(2500.0 * particle_volumes_m3(SETTLE_D_M / 2))
    eps_p = float(particle_volumes_m3(SETTLE_D_M / 2) / built.coupling.mesh.cell_volume_m3)
    dv, re = settle_intervals(built, 8)
    b = float(built.drag_response.last[3][0])
    tau = float(relaxation_time_s(2500.0, SETTLE_D_M, 10.0, "koch_hill", eps_p, re[1:].mean()))
    assert abs(math.log(b * tau / mass)) <= 0.5 * math.log(2.0) / 2 + 0.01
    interval_s = steps * built.dt_s
    f = 1 - (mass / tau / b) * (1 - math.exp(-b * interval_s / mass))
    assert 0 <= f < 0.3
    assert np.all(dv[:3] < 0)
    assert dv[1] / dv[0] == pytest.approx(f, abs=0.03)
    slip = built.coupling.last.u_f_seen_m_s[0, 1] - dv.sum()     # released at rest
    balance = (1 - 1000.0 / 2500.0) * 9.81 * tau       # submerged weight over c_t (Stokes: c_t = c)
    assert slip == pytest.approx(balance, rel=0.03)


@needs_solver
@pytest.mark.parametrize("within", [False, True])
def test_the_fluid_step_is_held_within_tau_p_when_asked(tmp_path, within):
    """``coupling.fluid_step_within_tau_p``: over an exchange of 3 tau_p (per-step response)
    the solver takes steps no longer than the grain's Stokes relaxation time rho_p d^2 / (18 mu)
    (tau_p at any slip is shorter); without it the quiet tank's Courant step lets it take
    fewer, each up to fluid.max_delta_t_s."""
    from base.fluid import FluidSpec
    tau_stokes_s = 2500.0 * SETTLE_D_M ** 2 / (18 * 10.0)
    scene = settling_scene(tmp_path)
    dry = build(dataclasses.replace(scene, fluid=None, coupling=None,
                                    outputs=dataclasses.replace(scene.outputs, h5_path="")))
    steps = int(3 * tau_stokes_s / dry.dt_s)
    built = build(settling_scene(tmp_path, steps, drag_response="per_step",
                                 fluid_step_within_tau_p=within))
    interval_s = steps * built.dt_s
    assert interval_s > 2.5 * tau_stokes_s and FluidSpec.max_delta_t_s > 1.5 * tau_stokes_s
    settle_intervals(built, 10)      # OpenFOAM lengthens its step by at most 1.2x a step
    taken = built.coupling.last_fluid.n_fluid_steps
    built.coupling.stop()
    if within:
        assert taken >= math.ceil(interval_s / tau_stokes_s)
    else:
        assert taken <= math.ceil(interval_s / (0.99 * FluidSpec.max_delta_t_s))
