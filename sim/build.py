"""Assemble YADE's scene from a ``Scene``: only the components the scene names get engines.

Engine order (each addressed by its label, never by position; tests/test_scenes.py runs the
README's example of it):
  force_resetter, collider, interactions        every scene
  point_load_<k>                                 one per PointLoad (before newton: the
                                                 forces must be in O.forces when it integrates)
  bond_breakage                                  a breakable net (after interactions: it reads
                                                 this step's bond forces)
  debris_removal                                 debris in a channel
  fluid_coupling                                 a fluid (before newton: its forces are held
                                                 for the interval)
  drag_response_<k>                              coupling.drag_response "per_step": one
                                                 LinearDragEngine per level (every step)
  reporters                                      outputs asked for (after interactions: they
                                                 read this step's forces)
  kinetic_damping                                run.relaxation (it needs this step's forces)
  newton
  static_check                                   run.static (kinetic energy or unbalanced force)
  watchdog                                       run.watchdog_interval_steps > 0
  progress                                       every scene; woken by sim.run.run

A net with ``barrier.settle_unbalanced_ratio`` > 0 first settles alone under gravity
(``settle_barrier``, its own engines); the debris, walls and fluid are added after it.
"""
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field

import numpy as np

from barrier_builders.barrier_types import barrier_net
from barrier_builders.place import NODE_GROUP_MASK, node_material, place_net
from base.validate import ParameterError

from . import reporters as rep
from .bonds import BondReader, bond_stiffness_table
from .bulk import BodyTable
from .clock import RunClock, cpu_s
from .contacts import yade_material
from .engines.breakage import BondBreakage
from .engines.relaxation import KineticDamping, StaticCheck, scale_masses_for_relaxation
from .engines.removal import DebrisAccounting
from .output import H5Writer, check_free_space, check_output_folder
from .timestep import bond_critical_dt


@dataclass
class Built:
    """Handles on what ``build`` made: the placed net, readers, the writer, the time step."""
    scene: object
    placed: object = None
    bond_reader: object = None
    breakage: object = None
    dispatcher: object = None
    writer: object = None
    dt_s: float = 0.0
    dt_limit_s: float = math.inf
    load_body_ids: tuple = ()
    static_check: object = None
    kinetic_damping: object = None
    interaction_loop: object = None
    material_ids: dict = field(default_factory=dict)
    wall_ids: dict = field(default_factory=dict)
    debris: object = None
    debris_radii_m: object = None
    clock: RunClock = field(default_factory=RunClock)
    coupling: object = None
    drag_response: object = None     # sim.engines.drag_response, coupling.drag_response "per_step"
    coupling_interval_steps: int = 0
    fluid_spec: object = None        # scene.fluid as the solver runs it (fluid_spec_for)
    watchdog: object = None
    velocity_marks: object = None
    static_reached: bool = False
    settled: object = None


def _barrier(scene, built):
    b = scene.barrier
    net = barrier_net(b)
    mat = node_material(b.node.young_Pa, b.node.poisson, b.node.density_kg_m3,
                        b.node.friction_coefficient, law=b.bond_law,
                        wire_strain_stress=b.wire_strain_stress, wire_diameter_m=b.wire_diameter_m)
    built.placed = place_net(net, b.props_by_component, mat, law=b.bond_law)
    if b.node_inertia_scale != 1.0:
        from yade import O
        for i in built.placed.body_ids:
            st = O.bodies[int(i)].state
            st.inertia = st.inertia * b.node_inertia_scale
    built.bond_reader = BondReader(built.placed)
    if b.bond_law == "parallel_bond" and built.placed.breakable:
        built.breakage = BondBreakage(built.placed, built.bond_reader,
                                      max_interval_steps=b.breakage_max_interval_steps,
                                      sweep_interval_steps=b.breakage_sweep_interval_steps,
                                      margin=b.breakage_margin)


def barrier_dt_limit(placed):
    """Stable-step bound (s) of the placed net from its bonds' stiffness and the nodes'
    mass and rotational inertia (``sim.timestep``)."""
    from yade import O
    ids = placed.body_ids
    mass = np.array([O.bodies[int(i)].state.mass for i in ids])
    inertia = np.array([O.bodies[int(i)].state.inertia[0] for i in ids])
    local = np.searchsorted(ids, placed.bond_body_ids)
    k = bond_stiffness_table(placed)
    return bond_critical_dt(mass, inertia, local, k[:, 0], k[:, 1], k[:, 2], k[:, 3],
                            placed.initial_length_m, free=~placed.net.anchored)


def _point_loads(scene, built):
    from yade import ForceEngine, Vector3
    engines, ids = [], []
    nodes = built.placed.net.nodes
    for k, load in enumerate(scene.point_loads):
        pts = np.asarray(load.points_m, float)
        nearest = np.argmin(np.linalg.norm(nodes[None, :, :] - pts[:, None, :], axis=2), axis=1)
        if np.any(built.placed.net.anchored[nearest]):
            raise ParameterError(f"point_loads[{k}]: a load point's nearest node is anchored")
        body = [int(i) for i in built.placed.body_ids[nearest]]
        ids.append(tuple(body))
        engines.append(ForceEngine(ids=body, force=Vector3(*load.force_N), label=f"point_load_{k}"))
    built.load_body_ids = tuple(ids)
    return engines


def _choose_dt(scene, built):
    limits = []
    if built.placed is not None:
        limits.append(barrier_dt_limit(built.placed))
    if built.debris is not None:
        limits.append(debris_dt_limit(scene, built))
    built.dt_limit_s = min(limits) if limits else math.inf
    if scene.run.dt_s:
        if scene.run.dt_s > built.dt_limit_s:
            if not scene.run.force_dt:
                raise ParameterError(f"run.dt_s={scene.run.dt_s:g}: above the stable limit "
                                     f"{built.dt_limit_s:.3g} s; set run.force_dt to run anyway")
            warnings.warn(f"run.dt_s={scene.run.dt_s:g} s exceeds the stable limit "
                          f"{built.dt_limit_s:.3g} s (forced)")
        return scene.run.dt_s
    if not math.isfinite(built.dt_limit_s):
        raise ParameterError("run.dt_s=0 (automatic) but the scene has nothing to take a step from")
    return scene.run.dt_safety * built.dt_limit_s


def default_reporters(scene):
    """The reporters a scene's components call for, at the scene's report interval."""
    dt = scene.outputs.report_interval_s
    out = [rep.EnergyReporter(dt), rep.RunCostReporter(dt)]
    if scene.barrier is not None:
        out += [rep.AnchorReactionReporter(dt), rep.BondForceReporter(dt), rep.NetDeformationReporter(dt)]
    if scene.debris is not None:
        out.append(rep.DebrisReporter(dt))
        if scene.barrier is not None:
            out.append(rep.ImpactReporter(dt))
    if scene.fluid is not None:
        out.append(rep.FluidReporter(dt))
    if scene.outputs.snapshot_interval_s > 0:
        out.append(rep.SnapshotReporter(scene.outputs.snapshot_interval_s))
    return out


@dataclass
class Settled:
    """What ``settle_barrier`` did: relaxation steps and CPU, the residual, and the settled
    sag: the largest elongation along x and that of the centre-span column (Fig. 18)."""
    steps: int = 0
    cpu_s: float = 0.0
    unbalanced_ratio: float = math.inf
    max_elongation_x_m: float = 0.0
    centre_sag_x_m: float = 0.0
    static_reached: bool = False        # set by the StaticCheck
    static_check: object = None
    kinetic_damping: object = None

    def attrs(self):
        return {"settle_steps": self.steps, "settle_cpu_s": self.cpu_s,
                "settle_unbalanced_ratio": self.unbalanced_ratio,
                "settled_max_elongation_x_m": self.max_elongation_x_m,
                "settled_centre_sag_x_m": self.centre_sag_x_m}


def centre_column(net):
    """Indices of the nodes of the column whose mean z is nearest the net's mid-width."""
    z = net.nodes[:, 2]
    cols = np.unique(net.col)
    mean_z = np.array([z[net.col == c].mean() for c in cols])
    return np.flatnonzero(net.col == cols[np.argmin(np.abs(mean_z - 0.5 * (z.min() + z.max())))])


def settle_barrier(scene, built):
    """Relax the placed net alone (no debris, walls or fluid yet) under gravity to
    ``barrier.settle_unbalanced_ratio`` by the static relaxation (mass scaling, kinetic
    damping, ``StaticCheck``), then give the nodes back their true masses and inertia and
    gravity back to NewtonIntegrator, zero every velocity and reset the clock: the run
    starts at t = 0 from the net at rest. The bonds keep their unstressed reference length,
    so the settled net carries its self-weight tension."""
    from dataclasses import replace
    from yade import (O, Bo1_Sphere_Aabb, ForceResetter, InsertionSortCollider, NewtonIntegrator,
                      PyRunner, Vector3, utils)
    import __main__
    placed, barrier = built.placed, scene.barrier
    if scene.walls is not None and "bottom" not in placed.net.anchor_edges:
        # the bed is not there yet: a net free at its foot would sag through it
        raise ParameterError(f"barrier.settle_unbalanced_ratio={barrier.settle_unbalanced_ratio!r}: "
                             f"the net settles before the bed exists, so it needs its bottom edge "
                             f"anchored (anchor_edges {placed.net.anchor_edges!r}); set it to 0")
    free = [int(i) for i in placed.body_ids[~placed.net.anchored]]
    true = [(O.bodies[i].state.mass, Vector3(O.bodies[i].state.inertia)) for i in free]
    cpu0 = cpu_s()
    settled = Settled(kinetic_damping=KineticDamping(free))
    settled.static_check = StaticCheck(settled, replace(scene.run, static_kinetic_energy_J=0.0,
                                                        static_unbalanced_ratio=barrier.settle_unbalanced_ratio))
    scale_masses_for_relaxation(placed, scene.gravity_m_s2)
    O.dt = scene.run.dt_safety * barrier_dt_limit(placed)
    engines = O.engines
    __main__._debrisflow_settle = settled
    every = scene.run.static_check_interval_steps
    # engines of its own but the interaction loop: a collider keeps the NewtonIntegrator it
    # first ran with (it paces itself on its speeds)
    O.engines = [ForceResetter(label="settle_force_resetter"),
                 InsertionSortCollider([Bo1_Sphere_Aabb()], avoidSelfInteractionMask=NODE_GROUP_MASK,
                                       label="settle_collider"),
                 built.interaction_loop,
                 PyRunner(command="_debrisflow_settle.kinetic_damping()", iterPeriod=1,
                          label="settle_kinetic_damping"),       # before newton, as in build
                 NewtonIntegrator(gravity=(0.0, 0.0, 0.0), damping=0.0, label="settle_newton"),
                 PyRunner(command="_debrisflow_settle.static_check()", iterPeriod=every,
                          label="settle_static_check")]
    while not settled.static_reached and O.iter < barrier.settle_max_steps:
        O.run(min(every, barrier.settle_max_steps - O.iter), True)
    settled.steps, settled.unbalanced_ratio = O.iter, utils.unbalancedForce()
    if not settled.static_reached:
        raise ParameterError(f"barrier.settle_unbalanced_ratio={barrier.settle_unbalanced_ratio!r}: "
                             f"not reached in barrier.settle_max_steps={barrier.settle_max_steps!r} "
                             f"(unbalanced-force ratio {settled.static_check.unbalanced_ratio:.3g}); "
                             "raise the steps or the ratio")
    for i, (mass, inertia) in zip(free, true):
        st = O.bodies[i].state
        st.mass, st.inertia = mass, inertia
        st.vel = st.angVel = Vector3.Zero
        O.forces.setPermF(i, Vector3.Zero)
    O.engines = engines
    O.resetTime()
    for a, b in placed.bond_body_ids:   # YADE's law zeroes the shear force of a bond made at this step
        O.interactions[int(a), int(b)].iterMadeReal = -1
    d = np.array([tuple(O.bodies[int(i)].state.pos) for i in placed.body_ids]) - placed.net.nodes
    settled.max_elongation_x_m = float(d[:, 0].max())
    settled.centre_sag_x_m = float(d[centre_column(placed.net), 0].max())
    settled.cpu_s = cpu_s() - cpu0
    print(f"[settle] net at rest under gravity after {settled.steps} relaxation steps "
          f"({settled.cpu_s:.1f} s CPU, unbalanced-force ratio {settled.unbalanced_ratio:.3g}): "
          f"largest elongation along x {settled.max_elongation_x_m:.4g} m, centre span "
          f"{settled.centre_sag_x_m:.4g} m", flush=True)
    return settled


def _interaction_loop(scene):
    """Only the functors for the pairs the scene has: bonds, debris contacts, walls."""
    import yade
    wire = scene.barrier is not None and scene.barrier.bond_law == "wire"
    geoms, physs, laws = [], [], []
    if scene.barrier is not None and not wire:
        geoms.append(yade.Ig2_Sphere_Sphere_ScGeom6D())
        physs.append(yade.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys())
        laws.append(yade.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(label="bond_law"))
    if wire:
        geoms.append(yade.Ig2_Sphere_Sphere_ScGeom())
        physs.append(yade.Ip2_WireMat_WireMat_WirePhys(linkThresholdIteration=0))
        laws.append(yade.Law2_ScGeom_WirePhys_WirePM(linkThresholdIteration=0, label="bond_law"))
    if scene.debris is not None:
        if scene.barrier is None:
            geoms.append(yade.Ig2_Sphere_Sphere_ScGeom())
        if scene.walls is not None:
            geoms.append(yade.Ig2_Wall_Sphere_ScGeom())
        physs.append(yade.Ip2_FrictMat_FrictMat_MindlinPhys(label="hertz_mindlin"))
        laws.append(yade.Law2_ScGeom_MindlinPhys_Mindlin(label="contact_law"))
    return yade.InteractionLoop(geoms, physs, laws, label="interactions")


def _restitution_by_pair(scene, built):
    """MatchMaker on material ids: each pair's restitution (normal and tangential)."""
    from yade import MatchMaker
    d = scene.debris.material
    pairs = [(built.material_ids["debris"], built.material_ids["debris"], d.restitution)]
    if "wall" in built.material_ids:
        pairs.append((built.material_ids["debris"], built.material_ids["wall"], scene.walls.material.restitution))
    if "barrier_node" in built.material_ids:
        pairs.append((built.material_ids["debris"], built.material_ids["barrier_node"],
                      scene.barrier.node.restitution))
        if "wall" in built.material_ids:   # the net's bottom row rests on the bed
            pairs.append((built.material_ids["wall"], built.material_ids["barrier_node"],
                          scene.barrier.node.restitution))
    ip2 = [f for f in built.interaction_loop.physDispatcher.functors if f.label == "hertz_mindlin"][0]
    ip2.en = MatchMaker(matches=pairs)
    ip2.es = MatchMaker(matches=pairs)


def _debris(scene, built):
    from .debris import add_grains, add_walls
    from yade import O
    built.material_ids["debris"] = O.materials.append(yade_material(scene.debris.material, "debris"))
    if scene.walls is not None:
        built.material_ids["wall"] = O.materials.append(yade_material(scene.walls.material, "wall"))
        built.wall_ids = add_walls(scene.channel, scene.walls, built.material_ids["wall"])
    ids, masses = add_grains(scene.debris, built.material_ids["debris"])
    built.debris = DebrisAccounting(scene.channel, ids, masses, BodyTable())
    radii = np.array([O.bodies[int(i)].shape.radius for i in ids])
    built.debris_radii_m = radii


def debris_dt_limit(scene, built):
    """Hertz step bounds of the pairs present, at the scene's largest expected impact speed."""
    from .contacts import pair_dt
    d = scene.debris
    r_min = float(built.debris_radii_m.min())
    v = d.max_impact_speed_m_s
    limits = [pair_dt(r_min, d.material, r_min, d.material, v)]
    if scene.walls is not None:
        limits.append(pair_dt(r_min, d.material, None, scene.walls.material, v))
    if scene.barrier is not None:
        node = scene.barrier.node
        limits.append(pair_dt(r_min, d.material, node.radius_m, node, v))
        # the node's side: its mass against the debris' stiffness at the same overlap
        limits.append(pair_dt(node.radius_m, node, r_min, d.material, v))
    return min(limits)


def build(scene, reporters=None, fluid_restart_s=None, settle=True):
    """Reset ``O`` and fill it from ``scene``; return the Built handles. ``fluid_restart_s``
    (``sim.checkpoint.resume``): the fluid continues from its fields saved at that time.
    ``settle`` False skips ``barrier.settle_unbalanced_ratio`` (a resume loads the settled net)."""
    from yade import (O, Bo1_Sphere_Aabb, Bo1_Wall_Aabb, ForceResetter, InsertionSortCollider,
                      NewtonIntegrator, PyRunner)
    import __main__
    check_output_folder(scene)
    O.reset()
    built = Built(scene=scene)
    built.interaction_loop = _interaction_loop(scene)
    bounds = [Bo1_Sphere_Aabb()] + ([Bo1_Wall_Aabb()] if scene.walls is not None else [])
    engines = [ForceResetter(label="force_resetter"),
               InsertionSortCollider(bounds, avoidSelfInteractionMask=NODE_GROUP_MASK,
                                     label="collider"),
               built.interaction_loop]
    O.engines = engines  # bonds are created through the interaction loop's functors
    gravity = tuple(scene.gravity_m_s2)
    if scene.barrier is not None:
        _barrier(scene, built)
        built.material_ids["barrier_node"] = built.placed.material_id
        if scene.run.relaxation == "mass_scaled":
            scale_masses_for_relaxation(built.placed, gravity)
            gravity = (0.0, 0.0, 0.0)
        elif settle and scene.barrier.settle_unbalanced_ratio > 0:
            built.settled = settle_barrier(scene, built)    # before the debris and the fluid
    if scene.debris is not None:
        _debris(scene, built)
        _restitution_by_pair(scene, built)
    if scene.point_loads:
        engines += _point_loads(scene, built)
    if built.breakage is not None:
        engines.append(PyRunner(command="_debrisflow_built.breakage()", iterPeriod=1,
                                label="bond_breakage"))
    built.dt_s = _choose_dt(scene, built)
    O.dt = built.dt_s                       # the coupling interval is a number of DEM steps
    if built.debris is not None and scene.channel is not None:
        engines.append(PyRunner(command="_debrisflow_built.debris()", label="debris_removal",
                                iterPeriod=max(1, int(scene.debris.removal_interval_s / built.dt_s))))
    if scene.fluid is not None:
        from .engines.coupling import (FluidCoupling, check_centre_porosity, check_interval,
                                       drag_response_for, fluid_spec_for, interval_steps_for)
        built.coupling_interval_steps = interval_steps_for(scene, built, built.dt_s)
        check_interval(scene, built, built.dt_s)     # before the solver starts
        built.fluid_spec = fluid_spec_for(scene, built, built.dt_s)
        check_centre_porosity(scene, built, built.dt_s)
        base = os.path.splitext(scene.outputs.h5_path)[0] if scene.outputs.h5_path else \
            tempfile.mkdtemp(prefix="debrisflow_")
        built.drag_response = drag_response_for(scene, built, built.dt_s)
        built.coupling = FluidCoupling(scene, built, base + "_fluid", restart_time_s=fluid_restart_s)
        engines.append(PyRunner(command="_debrisflow_built.coupling()",
                                iterPeriod=built.coupling_interval_steps, initRun=True,
                                label="fluid_coupling"))  # at step 0 too: no interval without fluid
        if built.drag_response is not None:
            engines += built.drag_response.engines()
    if scene.outputs.h5_path:
        check_free_space(scene, len(O.bodies))
        built.writer = H5Writer(scene.outputs.h5_path, scene.to_json(), scene.outputs.flush_interval_wall_s)
        built.writer.set_attr("dt_s", built.dt_s)
        built.writer.set_attr("dt_limit_s", built.dt_limit_s)
        for key, value in (built.settled.attrs().items() if built.settled is not None else ()):
            built.writer.set_attr(key, value)
        chosen = default_reporters(scene) if reporters is None else reporters
        period = max(1, int(min(r.interval_s for r in chosen) / built.dt_s)) if chosen else 1
        built.dispatcher = rep.Dispatcher(built, chosen, built.writer, period * built.dt_s)
        engines.append(PyRunner(command="_debrisflow_built.dispatcher()", iterPeriod=period,
                                label="reporters"))
    readers = [e for e in engines if e.label in ("fluid_coupling", "reporters")]
    if built.debris is not None and readers:     # after the velocity readers, before newton
        from .engines.marks import VelocityMarks
        built.velocity_marks = VelocityMarks(built.debris, [e.label for e in readers])
        engines.append(PyRunner(command="_debrisflow_built.velocity_marks()",
                                iterPeriod=built.velocity_marks.first_period(readers), label="velocity_mark"))
    if scene.run.relaxation != "none":     # before newton: it needs this step's forces
        built.kinetic_damping = KineticDamping(built.placed.body_ids[~built.placed.net.anchored])
        engines.append(PyRunner(command="_debrisflow_built.kinetic_damping()", iterPeriod=1,
                                label="kinetic_damping"))
    engines.append(NewtonIntegrator(gravity=gravity, damping=scene.run.local_damping,
                                    label="newton"))
    if scene.run.static:
        built.static_check = StaticCheck(built, scene.run)
        engines.append(PyRunner(command="_debrisflow_built.static_check()",
                                iterPeriod=scene.run.static_check_interval_steps, label="static_check"))
    if scene.run.watchdog_interval_steps:
        from .engines.watchdog import Watchdog
        built.watchdog = Watchdog(built, scene.run.watchdog_interval_steps)
        engines.append(PyRunner(command="_debrisflow_built.watchdog()",
                                iterPeriod=scene.run.watchdog_interval_steps, label="watchdog"))
    engines.append(PyRunner(command="_debrisflow_progress()", realPeriod=scene.outputs.progress_interval_wall_s,
                            label="progress", dead=True))   # run() wakes it
    O.engines = engines
    # PyRunner commands run in __main__'s namespace: the handles are put there
    __main__._debrisflow_built = built
    return built
