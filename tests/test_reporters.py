"""The dispatcher's contract with reporters: declared needs only, each quantity read once."""
import numpy as np
import pytest

from sim import reporters as rep


class CountingState(rep.State):
    reads = 0

    def _read_kinetic_energy_J(self):
        CountingState.reads += 1
        return 1.5


class Needs(rep.Reporter):
    name = "needs_energy"
    needs = ("kinetic_energy_J",)

    def report(self, state, writer):
        writer.append(self.name, "kinetic_energy_J", state.kinetic_energy_J, "J")


class Sneaky(rep.Reporter):
    name = "sneaky"
    needs = ()

    def report(self, state, writer):
        writer.append(self.name, "kinetic_energy_J", state.kinetic_energy_J, "J")


class ListWriter:
    def __init__(self):
        self.rows = []

    def append(self, group, key, value, unit):
        self.rows.append((group, key, value, unit))


def test_a_quantity_is_read_once_per_step_for_all_reporters():
    CountingState.reads = 0
    state, writer = CountingState(built=None), ListWriter()
    for r in (Needs(0.1), Needs(0.1)):
        r.report(state.view(r), writer)
    assert CountingState.reads == 1
    assert [row[2] for row in writer.rows] == [1.5, 1.5]


def test_reading_an_undeclared_quantity_names_it():
    state = CountingState(built=None)
    with pytest.raises(AttributeError, match="'sneaky' reads 'kinetic_energy_J'"):
        Sneaky(0.1).report(state.view(Sneaky(0.1)), ListWriter())


def test_unknown_need_is_refused_with_the_valid_ones():
    class Typo(rep.Reporter):
        name = "typo"
        needs = ("kinetic_energy",)

    with pytest.raises(ValueError, match=r"needs \['kinetic_energy'\].*kinetic_energy_J"):
        rep.Dispatcher(None, [Typo(0.1)], ListWriter(), 0.01)


def test_every_default_reporter_declares_real_quantities():
    known = rep.State.quantities()
    for cls in (rep.EnergyReporter, rep.AnchorReactionReporter, rep.BondForceReporter,
                rep.NetDeformationReporter, rep.ImpactReporter, rep.DebrisReporter,
                rep.FluidReporter, rep.SnapshotReporter):
        assert set(cls.needs) <= known, cls.name


# ---------------------------------------------------------------------------------------
# Eq. 24: the total tensile force does not depend on how the net is numbered

def renumbered(nodes, bonds, rng):
    """The same net with its nodes in another order, its bonds in another order and half of
    them listed end to start: (nodes, bonds, old node index of each new node, old bond of
    each new bond)."""
    perm = rng.permutation(len(nodes))             # new node k is old node perm[k]
    new_of_old = np.argsort(perm)
    order = rng.permutation(len(bonds))
    new_bonds = new_of_old[bonds[order]]
    flip = rng.random(len(bonds)) < 0.5
    new_bonds[flip] = new_bonds[flip, ::-1]
    return nodes[perm], new_bonds, perm, order


def test_total_tensile_force_of_collinear_bonds_adds_their_tensions():
    """Two vertical bonds in a line, both in tension T, listed one upward and one downward:
    their pulls on their upper ends are parallel, so |sum| = 2 T (the end-to-end axes as
    listed would cancel to 0). A level bond points to +z: with a vertical one at right
    angles, |sum| = sqrt(T1^2 + T2^2)."""
    nodes = np.array([[0.0, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.2, 0.0], [0.0, 0.2, 0.1]])
    bonds = np.array([[0, 1], [2, 1]])
    o = rep.installed_bond_orientation(nodes, bonds)
    assert list(o) == [1.0, -1.0]
    assert rep.total_tensile_force_N(nodes, bonds, np.array([-3.0, -3.0]), o) == pytest.approx(6.0, rel=1e-15)
    level = np.array([[3, 2], [0, 1]])
    o = rep.installed_bond_orientation(nodes, level)
    assert list(o) == [-1.0, 1.0]
    assert rep.total_tensile_force_N(nodes, level, np.array([-3.0, -4.0]), o) == pytest.approx(5.0, rel=1e-15)
    assert rep.total_tensile_force_N(nodes, level, np.array([2.0, -4.0]), o) == pytest.approx(4.0, rel=1e-15)


@pytest.mark.parametrize("barrier", ["I", "III", "rectangular", "diamond"])
def test_total_tensile_force_does_not_depend_on_the_numbering(barrier):
    """A net deformed at random (out of plane by up to 0.1 m, in plane by 5 mm) with random
    normal forces (two thirds in tension), renumbered five ways: the same Eq. 24 value to
    rounding. The orientation is computed from each numbering's own installed positions."""
    from barrier_builders.barrier_types import build_barrier
    rng = np.random.default_rng(1)
    net = build_barrier(barrier, width_m=0.6, height_m=0.5)
    nodes, bonds = np.asarray(net.nodes), np.asarray(net.bonds)
    moved = nodes + rng.normal(0.0, [0.03, 0.005, 0.005], nodes.shape)
    f_n = rng.uniform(-100.0, 50.0, len(bonds))
    ref = rep.total_tensile_force_N(moved, bonds, f_n, rep.installed_bond_orientation(nodes, bonds))
    assert ref > 100.0
    for _ in range(5):
        new_nodes, new_bonds, perm, order = renumbered(nodes, bonds, rng)
        got = rep.total_tensile_force_N(moved[perm], new_bonds, f_n[order],
                                        rep.installed_bond_orientation(new_nodes, new_bonds))
        assert got == pytest.approx(ref, rel=1e-12)


def test_builders_list_bonds_from_their_lower_end():
    """Every builder numbers level by level from the bed (bonds i < j): the installed
    orientation is +1 for all bonds, so Eq. 24 is the sum of YADE's own bond force vectors
    (numbers reported before the orientation was defined are unchanged)."""
    from base.families import BARRIER_TYPES
    from barrier_builders.barrier_types import build_barrier
    for name in ("I", "II", "III", "hexagonal", "rectangular", "diamond"):
        assert name in BARRIER_TYPES
        net = build_barrier(name, width_m=0.6, height_m=0.5)
        assert np.all(rep.installed_bond_orientation(np.asarray(net.nodes), np.asarray(net.bonds)) == 1.0), name


# ---------------------------------------------------------------------------------------
# impact force: grains' contacts plus the fluid's force on the nodes, on the normal

class AttrWriter(ListWriter):
    def set_attr(self, key, value, path="/"):
        self.rows.append((path, key, value, "attr"))


def test_impact_adds_the_fluid_force_on_the_nodes_on_the_net_normal():
    """A flat net in the plane x = 1 (its normal is +x): the impact is the sum over nodes of
    the x components of the grains' contact forces plus the fluid's drag and buoyancy on the
    nodes; the resultant is the plain vector sum of both."""
    from types import SimpleNamespace
    from barrier_builders.barrier_types import build_barrier
    rng = np.random.default_rng(2)
    net = build_barrier("I", width_m=0.4, height_m=0.3, x0_m=1.0)
    n = len(net.nodes)
    placed = SimpleNamespace(net=net, body_ids=np.arange(10, 10 + n), bond_body_ids=10 + np.asarray(net.bonds))
    contact = rng.normal(0.0, 5.0, (n, 3))
    fluid = rng.normal(0.0, 1.0, (n, 3))
    state = SimpleNamespace(placed=placed, time_s=0.1, node_positions_m=np.asarray(net.nodes),
                            debris_forces_on_nodes_N=contact, fluid_forces_on_nodes_N=fluid)
    writer = ListWriter()
    rep.ImpactReporter(0.01).report(state, writer)
    got = {row[1]: row[2] for row in writer.rows}
    assert got["impact_force_N"] == pytest.approx(contact[:, 0].sum() + fluid[:, 0].sum(), rel=1e-12)
    np.testing.assert_allclose(got["resultant_N"], contact.sum(axis=0) + fluid.sum(axis=0), rtol=1e-12)


@pytest.mark.parametrize("barrier", ["I", "rectangular", "diamond"])
def test_node_normals_of_a_tilted_flat_net_are_the_plane_normal(barrier):
    """A net laid on the plane x = 1 + 0.3 y - 0.2 z: every node's normal is that plane's,
    (1, -0.3, 0.2) / |.|, to rounding, including the nodes whose bonded neighbours are
    collinear (the ends of Barrier I's vertical twists)."""
    from types import SimpleNamespace
    from barrier_builders.barrier_types import build_barrier
    net = build_barrier(barrier, width_m=0.6, height_m=0.5, x0_m=1.0)
    pos = np.array(net.nodes)
    pos[:, 0] += 0.3 * pos[:, 1] - 0.2 * pos[:, 2]
    placed = SimpleNamespace(body_ids=np.arange(5, 5 + len(pos)), bond_body_ids=5 + np.asarray(net.bonds))
    normal = rep.node_normals(pos, rep.two_ring_pairs(placed))
    expected = np.array([1.0, -0.3, 0.2]) / np.linalg.norm([1.0, -0.3, 0.2])
    np.testing.assert_allclose(normal, np.broadcast_to(expected, normal.shape), atol=1e-9)


def test_node_normals_of_some_nodes_are_those_of_the_whole_net():
    """The impact reporter fits the normals of the loaded nodes only: on a bulged net each
    picked node's normal is the one the fit over all nodes gives it."""
    from types import SimpleNamespace
    from barrier_builders.barrier_types import build_barrier
    net = build_barrier("I", width_m=0.6, height_m=0.5, x0_m=1.0)
    pos = np.array(net.nodes)
    pos[:, 0] += 0.4 * np.sin(np.pi * pos[:, 1] / 0.6) * np.sin(np.pi * pos[:, 2] / 0.5)
    placed = SimpleNamespace(body_ids=np.arange(len(pos)), bond_body_ids=np.asarray(net.bonds))
    pairs = rep.two_ring_pairs(placed)
    some = np.flatnonzero(np.random.default_rng(1).random(len(pos)) < 0.3)
    every = rep.node_normals(pos, pairs)
    assert np.ptp(every[:, 1]) > 0.1                # bulged: the normals differ from node to node
    np.testing.assert_allclose(rep.node_normals(pos, pairs, some), every[some], atol=1e-12)


# ---------------------------------------------------------------------------------------
# short YADE scenes: what the reporters measure

def _channel():
    from base.geometry import Channel
    return Channel(length_m=2.4, width_m=0.32, height_m=0.6, slope_deg=35.0, block_length_m=0.3,
                   block_height_m=0.3, barrier_x_m=1.2)


def _net_scene(tmp_path, name, sphere, anchor_edges):
    from base.debris import Debris
    from base.scene import Barrier, Outputs, RunControl, Scene, Walls
    ch = _channel()
    barrier = Barrier(barrier_type="I", net_params=(("width_m", ch.width_m), ("height_m", 0.3),
                                                    ("x0_m", ch.barrier_x_m), ("anchor_edges", anchor_edges)))
    return Scene.in_channel(ch, name=name, barrier=barrier, debris=Debris(spheres=(sphere,)), walls=Walls(),
                            outputs=Outputs(h5_path=str(tmp_path / f"{name}.h5"), report_interval_s=0.002),
                            run=RunControl(end_time_s=0.06))


def _contacts_with(body_ids, partner_ids):
    """Force on each body of ``body_ids`` from the bodies of ``partner_ids``, summed (N)."""
    from yade import O
    body_ids, partner_ids = set(int(i) for i in body_ids), set(int(i) for i in partner_ids)
    total = np.zeros(3)
    for i in O.interactions:
        if not i.isReal:
            continue
        f = np.array(i.phys.normalForce + i.phys.shearForce)   # on id2; minus it on id1
        if i.id2 in body_ids and i.id1 in partner_ids:
            total += f
        elif i.id1 in body_ids and i.id2 in partner_ids:
            total -= f
    return total


def test_a_net_resting_on_the_bed_with_no_debris_on_it_reports_no_impact(tmp_path):
    """Barrier I anchored at its sides only, its bottom row sagging onto the bed of the 35 deg
    channel under its own weight, one grain 1 m upstream that does not reach it in 0.06 s
    (rolling from rest: (5/7) g sin(theta) t^2 / 2 = 6 mm). The bed pushes the nodes (its
    force on them has a down-slope component the old count projected onto the net's normal),
    yet the impact force, its resultant and the loaded node count are exactly zero at every
    report."""
    pytest.importorskip("yade")
    import h5py
    from sim.build import build
    from sim.run import run
    from base.debris import LooseSphere
    scene = _net_scene(tmp_path, "bed", LooseSphere((0.1, 0.04, 0.16), 0.04), ("left", "right"))
    built = build(scene)
    run(built, progress=False)
    bed = _contacts_with(built.placed.body_ids, [built.wall_ids["bed"]])
    assert bed[1] > 0 and abs(bed[0]) > 1e-6
    with h5py.File(scene.outputs.h5_path) as f:
        im = f["series/impact"]
        assert len(im["impact_force_N"]) >= 25
        assert np.all(im["impact_force_N"][:] == 0) and np.all(im["resultant_N"][:] == 0)
        assert np.all(im["loaded_nodes"][:] == 0)


def test_a_grain_rolling_into_the_net_is_reported_as_impact(tmp_path):
    """A 0.04 m grain released against the net rolls into it: the reported resultant is minus
    the force the nodes put on the grain (Newton's third law, read from the grain's side of
    its contacts), and the impact force, its projection on the net's normal, is positive and
    no larger than the resultant."""
    pytest.importorskip("yade")
    import h5py
    from sim.build import build
    from sim.run import run
    from base.debris import LooseSphere
    ch = _channel()
    r = 0.04
    scene = _net_scene(tmp_path, "hit", LooseSphere((ch.barrier_x_m - 0.005 - r - 0.002, r, 0.16), r),
                       ("bottom", "left", "right"))
    built = build(scene)
    run(built, progress=False)
    on_grain = _contacts_with(built.debris.ids, built.placed.body_ids)
    with h5py.File(scene.outputs.h5_path) as f:
        impact = f["series/impact/impact_force_N"][:, 0]
        resultant = f["series/impact/resultant_N"][-1]
    assert np.linalg.norm(on_grain) > 0
    np.testing.assert_allclose(resultant, -on_grain, rtol=1e-9, atol=1e-12)
    assert 0 < impact[-1] <= np.linalg.norm(resultant) * (1 + 1e-12)


def test_retained_mass_is_counted_at_the_installed_line_when_the_net_tears(tmp_path):
    """The test-preset block launched at 10 m/s onto a net 100 x weaker than Table 3's tears
    it (tests/test_hard_cases.py): torn-off nodes travel downstream of the barrier's line
    (x = 1.2 m) with the grains. Retained is the mass of the grains upstream of that line,
    read from their final positions here; counting up to the most downstream node instead
    would call more of the grains retained."""
    pytest.importorskip("yade")
    import h5py
    from yade import O
    from sim import debris_impact
    from sim.build import build
    from sim.run import run
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "bond_strength_Pa": 1e6, "initial_speed_m_s": 10.0,
              "max_impact_speed_m_s": 12.0, "end_time_s": 0.3}
    scene = debris_impact.scene_from_params(params)
    built = build(scene)
    run(built, progress=False)
    x_line = params["barrier_x_m"]
    acc = built.debris
    alive = np.flatnonzero(acc.alive)
    x = np.array([O.bodies[int(i)].state.pos[0] for i in acc.ids[alive]])
    x_nodes = np.array([O.bodies[int(i)].state.pos[0] for i in built.placed.body_ids])
    upstream_kg = float(acc.masses[alive][x < x_line].sum())
    with h5py.File(scene.outputs.h5_path) as f:
        d = f["series/debris"]
        retained = d["retained_mass_kg"][-1, 0]
        fraction = d["retained_fraction"][-1, 0]
    assert retained == pytest.approx(upstream_kg, rel=1e-12)
    assert fraction == pytest.approx(upstream_kg / acc.initial_mass_kg, rel=1e-12)
    assert x_nodes.max() > x_line + 0.1
    assert float(acc.masses[alive][x < x_nodes.max()].sum()) > upstream_kg


@pytest.mark.parametrize("fluid", ["dry", "mixture"])
def test_f_t_is_the_mixture_mass_down_the_slope(tmp_path, fluid):
    """F_T = m_T g sin(theta), m_T the total mass of the mixture (paper, Fig. 8): for the
    test-preset block (0.3 x 0.3 m over the 0.32 m width; its 0.15 m cells end on the block's
    faces, and every grain lies inside it) the water that fills its pores is the block's
    volume less the grains' (rho_w = 1000 kg/m3); a dry twin's m_T is the grains alone."""
    pytest.importorskip("yade")
    import math
    import fluid as fluid_pkg
    import h5py
    from yade import O
    from sim import debris_impact
    from sim.build import build
    from sim.run import run
    if fluid == "mixture" and not fluid_pkg.solver_built():
        pytest.skip("solver not built (make setup)")
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "fluid": fluid, "end_time_s": 0.005}
    scene = debris_impact.scene_from_params(params)
    built = build(scene)
    ch = scene.channel
    r = np.array([O.bodies[int(i)].shape.radius for i in built.debris.ids])
    pos = np.array([tuple(O.bodies[int(i)].state.pos) for i in built.debris.ids])
    assert np.all(pos - r[:, None] >= 0) and np.all(pos + r[:, None] <= [ch.block_length_m, ch.block_height_m, ch.width_m])
    grains_kg = float(sum(O.bodies[int(i)].state.mass for i in built.debris.ids))
    run(built, progress=False)
    water_kg = 0.0
    if fluid == "mixture":
        water_kg = 1000.0 * (ch.block_length_m * ch.block_height_m * ch.width_m - np.sum(4 / 3 * math.pi * r ** 3))
    g_sin = 9.81 * math.sin(math.radians(ch.slope_deg))
    with h5py.File(scene.outputs.h5_path) as f:
        a = f["series/debris"].attrs
        assert a["F_T_N"] == pytest.approx((grains_kg + water_kg) * g_sin, rel=1e-9)
        assert a["F_T_grains_N"] == pytest.approx(grains_kg * g_sin, rel=1e-12)
        assert a["water_mass_kg"] == pytest.approx(water_kg, rel=1e-9, abs=0.0)


def test_total_tensile_force_of_a_deformed_net_in_yade_does_not_depend_on_the_numbering(monkeypatch):
    """A net anchored at its top edge, bulged out of plane (up to 20 mm) and stretched
    downward (0.1 %), one step in YADE, built twice: as the builder numbers it and with its
    nodes in a random order and half of its bonds listed end to start (YADE keeps the order
    it is given: those bonds' normal force vectors flip). YADE's normal force is total-form (k_n times the change of length), so
    the same shape gives the same tensions; the reported Eq. 24 force agrees to 1e-9. YADE's
    own normal force vectors summed as they come do not agree (they follow the ends' order):
    that is what the installed orientation removes."""
    pytest.importorskip("yade")
    import dataclasses
    from yade import O, Vector3
    from barrier_builders.barrier_types import barrier_net
    from base.scene import Barrier, RunControl, Scene
    import sim.build as sim_build
    from sim.build import build
    params = (("width_m", 0.24), ("height_m", 0.2), ("x0_m", 0.0), ("anchor_edges", ("top",)))
    barrier = Barrier(barrier_type="hexagonal", net_params=params)
    net = barrier_net(barrier)
    rng = np.random.default_rng(3)
    perm = rng.permutation(net.node_count)
    bonds = np.argsort(perm)[net.bonds]
    flip = rng.random(len(bonds)) < 0.5
    bonds[flip] = bonds[flip, ::-1]
    shuffled = dataclasses.replace(net, nodes=net.nodes[perm], bonds=bonds,
                                   anchored=net.anchored[perm], row=net.row[perm], col=net.col[perm],
                                   edge_flags=net.edge_flags[perm])

    def eq24_and_yade_sum(barrier):
        built = build(Scene(barrier=barrier, run=RunControl(end_time_s=1.0, dt_s=1e-7)))
        p0 = built.placed.net.nodes
        y0, h, z0, w = p0[:, 1].min(), np.ptp(p0[:, 1]), p0[:, 2].min(), np.ptp(p0[:, 2])
        for k in np.flatnonzero(~built.placed.net.anchored):
            x, y, z = p0[k]
            bulge = 0.02 * np.sin(np.pi * (z - z0) / w) * np.sin(np.pi * (y - y0) / h)
            O.bodies[int(built.placed.body_ids[k])].state.pos = Vector3(x + bulge, y - 1e-3 * (y0 + h - y), z)
        O.step()
        writer = AttrWriter()
        reporter = rep.BondForceReporter(1.0)
        reporter.report(rep.State(built).view(reporter), writer)
        eq24 = {row[1]: row[2] for row in writer.rows}["total_tensile_force_N"]
        yade_sum = np.sum([tuple(O.interactions[int(a), int(b)].phys.normalForce)
                           for a, b in built.placed.bond_body_ids], axis=0)
        return eq24, yade_sum

    ref, yade_ref = eq24_and_yade_sum(barrier)
    monkeypatch.setattr(sim_build, "barrier_net", lambda _: shuffled)
    got, yade_got = eq24_and_yade_sum(barrier)
    assert ref > 0
    assert got == pytest.approx(ref, rel=1e-9)
    assert np.linalg.norm(yade_ref) == pytest.approx(ref, rel=1e-9)
    assert abs(np.linalg.norm(yade_got) - ref) > 0.1 * ref


def test_a_reporter_sees_nothing_of_the_built_scene_but_its_needs():
    view = CountingState(built=None).view(Needs(0.1))
    with pytest.raises(AttributeError, match="'built'"):
        view.built


def test_a_grain_out_of_the_channel_counts_as_passed_before_it_is_removed():
    """The split does not wait for the removal engine: a grain beyond F3 or above F4 is
    passed at once, and the three masses still add up to the initial mass."""
    import types
    from sim.engines.removal import DebrisAccounting
    channel = types.SimpleNamespace(length_m=9.0, height_m=2.0)
    xyz = np.array([[1.0, 0.5, 0.0], [7.0, 0.5, 0.0], [9.5, 0.5, 0.0], [3.0, 2.5, 0.0]])
    table = types.SimpleNamespace(positions=lambda ids, all_positions=None: xyz[ids])
    acc = DebrisAccounting(channel, np.arange(4), np.array([1.0, 2.0, 4.0, 8.0]), table)
    retained, in_flight, passed = acc.split(retained_below_x_m=6.0)
    assert (retained, in_flight, passed) == (1.0, 2.0, 12.0)
