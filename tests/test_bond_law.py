"""Tier 2: one parallel bond in YADE, pulled, sheared, bent and twisted, and broken.

The elastic checks compare the bond's force or moment with the analytic increment of Eqs.
17-19 (k_n A du, k_s A du_s, k_n I dtheta, k_s J dtheta) for a displacement or rotation
imposed at constant rate; the increments are small (1e-8 of the length), so the geometric
terms that the increments neglect are below 1e-8 relative and the tolerance 1e-6 holds.
"""
import math

import pytest

pytest.importorskip("yade")

from sim.engines.breakage import CRITERIA
from barrier_builders.parallel_bond import section
from base.materials import BondProperties
from base.scene import Barrier, RunControl, Scene
from sim.build import build

LENGTH_M = 0.02
RADIUS_M = 0.005
K_N = 2e8           # N/m^3, the single wire of Table 3
SIGMA_C = 1e8       # Pa
AREA, INERTIA, POLAR = section(RADIUS_M)


def one_bond(sigma_c=math.inf, tau_c=math.inf, max_interval=20, anchor_edges=("left",), sweep_interval=100):
    from yade import O
    props = BondProperties(k_n_per_area_N_m3=K_N, sigma_c_Pa=sigma_c, tau_c_Pa=tau_c)
    scene = Scene(name="one_bond", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain",
                                  net_params=(("node_count", 2), ("spacing_m", LENGTH_M),
                                              ("anchor_edges", anchor_edges)),
                                  single_wire=props, breakage_max_interval_steps=max_interval,
                                  breakage_sweep_interval_steps=sweep_interval),
                  run=RunControl(end_time_s=1.0))
    built = build(scene)
    a, b = (int(i) for i in built.placed.bond_body_ids[0])
    moving = O.bodies[b].state
    moving.blockedDOFs = "xyzXYZ"
    return built, O.interactions[a, b], moving


def drive(state, steps, vel=(0, 0, 0), ang_vel=(0, 0, 0)):
    """Impose a rate for ``steps`` steps, then one still step so the law sees the end state."""
    from yade import O
    state.vel, state.angVel = vel, ang_vel
    for _ in range(steps):
        O.step()
    state.vel, state.angVel = (0, 0, 0), (0, 0, 0)
    O.step()
    return steps * O.dt


def rel_err(value, expected):
    return abs(value - expected) / abs(expected)


def test_pull_gives_axial_stiffness_times_elongation():
    built, inter, moving = one_bond()
    t = drive(moving, 50, vel=(0, 0, 1e-4))      # along the bond (z)
    f_n = inter.phys.normalForce.dot(inter.geom.normal)
    assert rel_err(-f_n, K_N * AREA * 1e-4 * t) < 1e-6
    # the breakage check's read (from the penetration depth) gives the same tension
    _, f_n_read, f_s, m_t, m_b = built.bond_reader.read()
    assert rel_err(-f_n_read[0], K_N * AREA * 1e-4 * t) < 1e-6 and f_s[0] == m_t[0] == m_b[0] == 0


def test_shear_gives_shear_stiffness_times_displacement():
    built, inter, moving = one_bond()
    t = drive(moving, 50, vel=(1e-4, 0, 0))
    assert rel_err(inter.phys.shearForce.norm(), K_N * AREA * 1e-4 * t) < 1e-6


def test_bending_gives_k_n_I_times_rotation_and_the_midpoint_shear():
    built, inter, moving = one_bond()
    t = drive(moving, 50, ang_vel=(0, 1e-2, 0))   # about y, normal to the bond
    theta = 1e-2 * t
    assert rel_err(inter.phys.moment_bending.norm(), K_N * INERTIA * theta) < 1e-6
    # rotating one end by theta moves the bond's mid-point by theta L/2 relative to it
    assert rel_err(inter.phys.shearForce.norm(), K_N * AREA * theta * LENGTH_M / 2) < 1e-6


def test_twist_gives_k_s_J_times_rotation():
    built, inter, moving = one_bond()
    t = drive(moving, 50, ang_vel=(0, 0, 1e-2))   # about the bond axis
    assert rel_err(inter.phys.moment_twist.norm(), K_N * POLAR * 1e-2 * t) < 1e-6
    assert inter.phys.shearForce.norm() < 1e-12


def pull_until_broken(built, inter, moving, vel=(0, 0, 0), ang_vel=(0, 0, 0), max_steps=200000):
    from yade import O
    moving.vel, moving.angVel = vel, ang_vel
    peak_tension = 0.0
    for _ in range(max_steps):
        O.step()
        if not inter.isReal:
            return peak_tension
        peak_tension = max(peak_tension, -inter.phys.normalForce.dot(inter.geom.normal))
    raise AssertionError("the bond never broke")


def test_pure_tension_breaks_at_sigma_c_A_natively():
    built, inter, moving = one_bond(sigma_c=SIGMA_C, tau_c=SIGMA_C)
    peak = pull_until_broken(built, inter, moving, vel=(0, 0, 0.05))
    # the last force the bond carried is within one step's increment of the limit
    step_increment = K_N * AREA * 0.05 * built.dt_s
    assert SIGMA_C * AREA - step_increment <= peak <= SIGMA_C * AREA
    built.breakage()
    log = built.breakage.log.as_array()
    assert len(log) == 1 and CRITERIA[int(log[0, 8])] == "tension_native"


@pytest.mark.parametrize("axial_fraction", [-0.5, 0.5])
def test_shear_breaks_at_tau_c_A_under_tension_and_compression(axial_fraction):
    """Eq. 22 has no friction term: with the bond held at an axial force of 0.5 sigma_c A
    (tension, -0.5, or compression, +0.5), shear breaks it at tau_c A, within one step's
    increment. YADE's cohesive law would cap the shear at tau_c A + F_n tan(phi) (F_n > 0 in
    compression, tan(phi) the nodes' friction coefficient): in tension it would have broken
    the bond below the 0.9 tau_c A at which this one is still whole, in compression only
    above tau_c A. Both ends' rotations are held, so no moment adds to sigma or tau."""
    built, inter, moving = one_bond(sigma_c=WEAK_SIGMA_C, tau_c=WEAK_SIGMA_C)
    from yade import O
    limit_N = WEAK_SIGMA_C * AREA
    pull_speed = 1e-4
    stretch_m = -axial_fraction * limit_N / (K_N * AREA)        # > 0 lengthens the bond
    steps = int(round(abs(stretch_m) / (pull_speed * built.dt_s)))
    drive(moving, steps, vel=(0, 0, math.copysign(pull_speed, stretch_m)))
    shear_speed = 1e-4
    increment_N = K_N * AREA * shear_speed * built.dt_s
    moving.vel = (shear_speed, 0, 0)
    tan_phi = built.scene.barrier.node.friction_coefficient
    seen_whole_at = None
    peak_shear_N = 0.0
    for _ in range(int(2 * limit_N / increment_N)):
        O.step()
        if not inter.isReal or inter.phys.cohesionBroken:      # broken: erased at the next step
            break
        f_n = inter.phys.normalForce.dot(inter.geom.normal)       # > 0 in compression
        f_s = inter.phys.shearForce.norm()
        assert abs(f_n / (axial_fraction * limit_N) - 1) < 0.05   # held (the shear adds ~2.5 %)
        assert inter.phys.moment_bending.norm() < 1e-12 and inter.phys.moment_twist.norm() < 1e-12
        peak_shear_N = f_s
        if seen_whole_at is None and f_s >= 0.9 * limit_N:
            seen_whole_at = (f_n, f_s)
    O.step()
    assert not inter.isReal, "the bond never broke"
    assert limit_N - 2 * increment_N <= peak_shear_N <= limit_N
    if axial_fraction < 0:       # in compression the peak bound above is what the old cap fails
        f_n, f_s = seen_whole_at
        assert f_s > limit_N + f_n * tan_phi     # whole beyond where the old cap broke it
    built.breakage()
    log = built.breakage.log.as_array()
    assert len(log) == 1 and CRITERIA[int(log[0, 8])] == "shear_native"


# Bending alone reaches sigma_c at theta = sigma_c / (k_n R): 100 rad for the Table 3 wire,
# so the bending tests take a weak bond (0.1 rad) and bend it purely: both ends turn
# opposite ways, which leaves the mid-point where it is (no shear).
WEAK_SIGMA_C = 1e5


def turn_first_end(built, ang_vel_y):
    """Turn the first node at -ang_vel_y; the test turns the second at +ang_vel_y."""
    from yade import O
    first = O.bodies[int(built.placed.bond_body_ids[0, 0])].state
    first.blockedDOFs = "xyzXYZ"
    first.angVel = (0, -ang_vel_y, 0)


def test_bending_breaks_by_sigma_max_within_the_check_delay():
    built, inter, moving = one_bond(sigma_c=WEAK_SIGMA_C, tau_c=math.inf, anchor_edges=())
    turn_first_end(built, 1.0)
    pull_until_broken(built, inter, moving, ang_vel=(0, 1.0, 0))
    log = built.breakage.log.as_array()
    assert len(log) == 1 and CRITERIA[int(log[0, 8])] == "sigma_max"
    # utilisation at the check that broke it: >= 1 and past 1 by less than 1 % of the load
    assert 1.0 <= log[0, 9] / WEAK_SIGMA_C < 1.01


def test_tension_with_bending_breaks_below_the_pure_tension_limit():
    """Eq. 22: sigma_max adds |M_s| R / I to the axial stress, so a bent bond fails at a
    lower axial force than sigma_c A."""
    built, inter, moving = one_bond(sigma_c=WEAK_SIGMA_C, tau_c=math.inf, anchor_edges=())
    turn_first_end(built, 1.0)
    peak = pull_until_broken(built, inter, moving, vel=(0, 0, 5e-5), ang_vel=(0, 1.0, 0))
    assert 0 < peak < 0.9 * WEAK_SIGMA_C * AREA
    log = built.breakage.log.as_array()
    assert CRITERIA[int(log[0, 8])] == "sigma_max"
    assert 1.0 <= log[0, 9] / WEAK_SIGMA_C < 1.01


def test_broken_bond_is_not_recreated_by_the_collider():
    from yade import O
    built, inter, moving = one_bond(sigma_c=SIGMA_C, tau_c=SIGMA_C)
    pull_until_broken(built, inter, moving, vel=(0, 0, 0.05))
    moving.vel = (0, 0, -0.05)      # push the nodes back towards (and past) each other
    ids = built.placed.bond_body_ids[0]
    for _ in range(4000):
        O.step()
    assert not O.interactions.has(int(ids[0]), int(ids[1])) or not O.interactions[int(ids[0]), int(ids[1])].isReal


def test_no_breakage_engine_for_an_unbreakable_net():
    from yade import O
    built, _, _ = one_bond()
    assert built.breakage is None
    assert "bond_breakage" not in [e.label for e in O.engines]


def test_wire_law_follows_its_strain_stress_curve():
    """The ``wire`` bond law (YADE's WireMat): monotonic pulling follows the piecewise-linear
    force-elongation curve that the strain-stress points and the wire's section give."""
    from yade import O
    curve = ((0.01, 2e8), (0.05, 4e8))
    diameter = 0.0027
    scene = Scene(name="wire", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain",
                                  net_params=(("node_count", 2), ("spacing_m", LENGTH_M)),
                                  bond_law="wire", wire_strain_stress=curve, wire_diameter_m=diameter),
                  run=RunControl(end_time_s=1.0, dt_s=1e-6))
    built = build(scene)
    a, b = (int(i) for i in built.placed.bond_body_ids[0])
    inter = O.interactions[a, b]
    moving = O.bodies[b].state
    moving.blockedDOFs = "xyzXYZ"
    area = math.pi * diameter**2 / 4
    strain_target = 0.02
    steps = int(round(strain_target * LENGTH_M / (0.1 * O.dt)))
    drive(moving, steps, vel=(0, 0, 0.1))
    elongation = -(inter.geom.penetrationDepth - (-(LENGTH_M - 2 * RADIUS_M)))
    strain = elongation / LENGTH_M
    (e1, s1), (e2, s2) = curve
    expected = area * (s1 + (strain - e1) * (s2 - s1) / (e2 - e1))
    assert rel_err(-inter.phys.normalForce.dot(inter.geom.normal), expected) < 1e-6


def test_quiet_bonds_are_read_every_max_interval_while_the_loaded_one_is_followed():
    """A chain of five bonds, all nodes held, the last node turned steadily: only the last
    bond bends. It breaks by sigma_max at a utilisation in [1, 1.01), as alone; the four
    unloaded bonds are read once every ``max_interval`` steps, not at every check the loaded
    bond needs near its limit."""
    from yade import O
    max_interval = 20
    props = BondProperties(k_n_per_area_N_m3=K_N, sigma_c_Pa=WEAK_SIGMA_C, tau_c_Pa=math.inf)
    scene = Scene(name="chain", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain",
                                  net_params=(("node_count", 6), ("spacing_m", LENGTH_M),
                                              ("anchor_edges", ())),
                                  single_wire=props, breakage_max_interval_steps=max_interval),
                  run=RunControl(end_time_s=1.0))
    built = build(scene)
    for i in built.placed.body_ids:
        O.bodies[int(i)].state.blockedDOFs = "xyzXYZ"
    last = built.placed.bond_body_ids[-1]
    inter = O.interactions[int(last[0]), int(last[1])]
    O.bodies[int(last[1])].state.angVel = (0, 1.0, 0)
    steps = 0
    while inter.isReal:
        O.step()
        steps += 1
        assert steps < 200000, "the bond never broke"
    log = built.breakage.log.as_array()
    assert len(log) == 1 and int(log[0, 2]) == len(built.placed.bond_body_ids) - 1
    assert CRITERIA[int(log[0, 8])] == "sigma_max" and 1.0 <= log[0, 9] / WEAK_SIGMA_C < 1.01
    quiet_reads_bound = 4 * (steps // max_interval + 2)
    assert built.breakage.checks > steps / max_interval + 1       # the loaded bond: followed
    assert built.breakage.bond_reads <= built.breakage.checks + quiet_reads_bound
    # the break moved load onto its neighbours: every intact bond is read at the next step
    reads, checks = built.breakage.bond_reads, built.breakage.checks
    O.step()
    assert built.breakage.checks == checks + 1 and built.breakage.bond_reads == reads + 4


def test_a_break_yade_made_itself_is_logged_within_the_sweep_interval():
    """A bond pulled past sigma_c A within one step: YADE erases it at once, before any rate
    could have been seen, so its own next read is ``max_interval`` steps away; the sweep for
    YADE's breaks logs it within ``sweep_interval`` steps."""
    from yade import O
    sweep = 7
    built, inter, moving = one_bond(sigma_c=SIGMA_C, tau_c=SIGMA_C, max_interval=1000, sweep_interval=sweep)
    O.step()
    O.step()                        # read once at rest: its next read is max_interval away
    moving.vel = (0, 0, 2 * SIGMA_C / K_N / built.dt_s)        # twice the limit's stretch in a step
    O.step()                        # the node moves; the law sees it at the next step
    moving.vel = (0, 0, 0)
    O.step()
    broke_at = O.iter
    assert not inter.isReal and len(built.breakage.log.rows) == 0
    while not built.breakage.log.rows:
        O.step()
        assert O.iter - broke_at <= sweep, "a break YADE made was not seen within the sweep interval"
    assert CRITERIA[int(built.breakage.log.as_array()[0, 8])] == "tension_native"


def test_a_sweep_that_finds_no_break_keeps_a_quiet_bonds_schedule():
    """A bond at rest is read every ``max_interval`` steps, on the step, while the sweeps for
    YADE's own breaks run every ``sweep_interval`` steps in between and read none."""
    from yade import O
    max_interval, sweep = 50, 7
    built, _, _ = one_bond(sigma_c=SIGMA_C, tau_c=SIGMA_C, max_interval=max_interval, sweep_interval=sweep)
    brk = built.breakage
    read_at = []
    for _ in range(4 * max_interval + 1):
        reads = brk.bond_reads
        O.step()
        if brk.bond_reads > reads:
            read_at.append(int(brk.last_read_iter[0]))
    assert len(read_at) == 4 and all(b - a == max_interval for a, b in zip(read_at, read_at[1:]))
    assert brk.checks >= 4 * max_interval // sweep


def test_bond_force_read_is_the_force_vector_norm_under_tension_and_shear():
    """``BondReader.magnitudes`` takes |F| from ``read``'s F_n and |F_s| (YADE keeps the shear
    force in the tangent plane); it must equal the norm of YADE's force vectors."""
    built, inter, moving = one_bond()
    drive(moving, 50, vel=(3e-5, 2e-5, 1e-4))          # pull and shear at once
    idx, f_n, f_s, _, _ = built.bond_reader.read()
    magnitude = built.bond_reader.magnitudes(f_n, f_s)
    vector = inter.phys.normalForce + inter.phys.shearForce
    assert f_n[0] < 0 and inter.phys.shearForce.norm() > 0.1 * abs(f_n[0])
    assert rel_err(magnitude[0], vector.norm()) < 1e-9
