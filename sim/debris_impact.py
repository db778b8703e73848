"""The debris-flow impact of the paper's Fig. 4 (Section 3), as a scene from parameters.

A bi-disperse block (L1 x H1 x W1 at the upstream end) released down the channel tilted by
theta, onto a barrier across the channel at x = L2, anchored to the bed and both side walls.
``fluid = "mixture"`` fills the block's pores with water (air elsewhere) and couples the
OpenFOAM solver (``sim.engines.coupling``); ``"dry"`` starts no fluid process at all. A dry run and
its mixture twin share the packing (same parameters and seed: the same cache entry).
``initial_speed_m_s`` launches the block down the channel (+x) at that speed (a fast impact);
``force_coupling_interval`` runs a coupling interval beyond the drag's stability limit
(``sim.engines.coupling.check_interval``) with a warning instead of refusing it.
``settle_unbalanced_ratio`` settles the net alone under gravity before the debris is released
onto it (``Barrier.settle_unbalanced_ratio``); 0 releases it onto an unstressed net, which
then sags and rings under its own weight as the debris comes.

Presets (the cost and error of their numerics are measured on the accuracy-cost study's
scene: studies/accuracy_cost, the README's "Accuracy and cost")
- ``paper``: the paper's Table 1 case, a mixture: Table 1 geometry and grain sizes (6,748
  grains at phi 0.4983, their pores filled with water), 7.5 s, at the quick numerics
  (automatic step x 0.5, 0.15 m cells, the automatic coupling interval). The paper's own
  steps: add ``dt_s`` 5e-7 and ``coupling_interval_steps`` 10; its dry twin: ``fluid 'dry'``.
- ``quick``: lengths scaled by 1/2 with the grain sizes kept (so about 1/8 of the grains and
  the same contact physics), simulated time scaled by sqrt(1/2) (Froude similarity: the
  flow's velocities scale with sqrt(g L), times with sqrt(L / g)); the net's spacing and
  wires are kept, so its stiffness relative to the debris load is 4x the paper's per unit
  area of impact: deflections are smaller than at full scale.
- ``study``: the ``quick`` geometry for 3 s (at 35 deg the impact force is stationary from
  about 2 s) with the grain-grain and grain-wall Young's moduli scaled by 0.1, which lifts
  their contact step limit (x 0.1^-0.4) to about the barrier's: the parametric studies'
  default, a few minutes a run.
- ``design``: the paper's geometry (Table 1) at the ``study`` fidelity for 4.5 s (the
  study preset's 3 s in Froude time at twice the length is 4.24 s, rounded up): full-scale
  barrier design runs.
- ``paper_fast``: the ``paper`` case (Table 1, mixture, 7.5 s) at twice ``design``'s step and
  more: grain and wall moduli x 0.01 (their Hertz bound x 2.5) and the nodes' rotational
  inertia x 8 (the net's bound, set by the nodes' spin, x 2.4; the net's mass is kept). Its
  error against the quick numerics, measured against the run-to-run scatter of twins on the
  accuracy-cost scene: studies/accuracy_cost/reference_fast. It steps at 0.6 of the bound
  and exchanges every 13 DEM steps (1.6 tau_p of the 10 mm nodes) with the drag's response
  applied every step and the solver's step held within tau_p: inside the scatter of the runs
  at 0.5 and the automatic 9 steps (studies/paper_twins/reference/response.md, step.md).
- ``reference``: the accuracy-cost study's scene, lengths scaled by 1/3 (grain sizes kept)
  for 2.2 s (the Froude time scale is 0.58: the impact is stationary from about 1.6 s), so
  that its finest settings run here within the hour.
- ``test``: a 0.3 m block in a 2.4 m channel for 1 s, for CI.

Net similarity (``net_similarity True`` on a preset with ``length_scale`` lambda < 1: quick and
study 1/2, reference 1/3). With the grains, the wires and the mesh spacing kept, the debris
load per unit area of net scales as lambda (rho g h, and rho v^2 with Froude's v^2 ~ g L) and
the span as lambda, so a wire's tension scales as lambda^2 (T ~ p L at the same sag angle).
The net's strain, deflection over span and bond utilisation are those of full scale when the
bonds' stiffness and strength per area scale as lambda^2 too: the row's
``bond_k_n_per_area_N_m3`` and ``bond_strength_Pa`` are then the full-scale values and the
scene's bonds carry them x lambda^2 (double twists and cables follow, x 2 and x 4). Without
it the reduced net is 1/lambda^2 times too stiff and strong for its load (4x at 1/2).
"""
import dataclasses
import math

from base.debris import Debris, DebrisSpec
from base.fluid import FluidSpec
from base.geometry import Channel
from base.materials import DEBRIS, WALL, BondProperties
from base.scene import Barrier, Coupling, Outputs, RunControl, Scene, Walls
from base.validate import ParameterError, check_choice, check_range, positive

DEFAULTS = dict(preset="quick", slope_deg=35.0, solid_fraction=0.4983, barrier_type="I",
                barrier_height_m=1.48, channel_length_m=9.0, channel_width_m=1.2,
                channel_height_m=2.0, block_length_m=1.2, block_height_m=1.05, barrier_x_m=6.0,
                diameters_m=(0.04, 0.08), mass_fractions=(0.2, 0.8), seed=0,
                bond_k_n_per_area_N_m3=2e8, bond_strength_Pa=1e8, end_time_s=7.5, dt_s=0.0,
                dt_safety=0.5, max_impact_speed_m_s=10.0, report_interval_s=0.005,
                snapshot_interval_s=0.25, out_dir=".", tag="",
                fluid="dry", cell_size_m=0.15, coupling_interval_steps=Coupling.interval_steps,
                drag_law=Coupling.drag, drag_response=Coupling.drag_response,
                porosity_method=Coupling.porosity,
                buoyancy_model=Coupling.buoyancy, smoothing_model=Coupling.smoothing,
                smoothing_length_m=Coupling.smoothing_length_m, fluid_max_co=FluidSpec.max_co,
                fluid_max_delta_t_s=FluidSpec.max_delta_t_s,
                fluid_step_within_tau_p=Coupling.fluid_step_within_tau_p,
                surface_tension_N_m=0.0, grain_young_scale=1.0,
                breakage_interval_steps=Barrier.breakage_max_interval_steps,
                breakage_sweep_interval_steps=Barrier.breakage_sweep_interval_steps,
                checkpoint_interval_s=0.0, flush_interval_wall_s=30.0, resume=False,
                initial_speed_m_s=0.0, force_coupling_interval=False,
                settle_unbalanced_ratio=1e-4, node_inertia_scale=Barrier.node_inertia_scale,
                length_scale=1.0, net_similarity=False)
PRESETS = {
    "paper": dict(fluid="mixture"),
    "quick": dict(channel_length_m=4.5, channel_width_m=0.6, channel_height_m=1.0,
                  block_length_m=0.6, block_height_m=0.525, barrier_x_m=3.0,
                  barrier_height_m=0.74, end_time_s=5.3, snapshot_interval_s=0.25, length_scale=0.5),
    "study": dict(channel_length_m=4.5, channel_width_m=0.6, channel_height_m=1.0,
                  block_length_m=0.6, block_height_m=0.525, barrier_x_m=3.0,
                  barrier_height_m=0.74, end_time_s=3.0, snapshot_interval_s=0.25,
                  grain_young_scale=0.1, length_scale=0.5),
    "design": dict(end_time_s=4.5, grain_young_scale=0.1),
    "paper_fast": dict(fluid="mixture", grain_young_scale=0.01, node_inertia_scale=8.0,
                       dt_safety=0.6, coupling_interval_steps=13, drag_response="per_step",
                       fluid_step_within_tau_p=True),
    "reference": dict(channel_length_m=3.0, channel_width_m=0.4, channel_height_m=0.7,
                      block_length_m=0.4, block_height_m=0.35, barrier_x_m=2.0,
                      barrier_height_m=0.49, end_time_s=2.2, snapshot_interval_s=0.5,
                      length_scale=1 / 3),
    "test": dict(channel_length_m=2.4, channel_width_m=0.32, channel_height_m=0.6,
                 block_length_m=0.3, block_height_m=0.3, barrier_x_m=1.2, barrier_height_m=0.3,
                 end_time_s=1.0, report_interval_s=0.005, snapshot_interval_s=0.25),
}


def scene_from_params(p):
    check_choice("preset", p["preset"], PRESETS)
    positive("barrier_height_m", p["barrier_height_m"])
    if p["barrier_height_m"] > p["channel_height_m"]:
        raise ParameterError(f"barrier_height_m={p['barrier_height_m']!r}: taller than the domain "
                             f"(channel_height_m={p['channel_height_m']!r}); allowed range is "
                             f"(0, {p['channel_height_m']:g}]")
    channel = Channel(length_m=p["channel_length_m"], width_m=p["channel_width_m"],
                      height_m=p["channel_height_m"], slope_deg=p["slope_deg"],
                      block_length_m=p["block_length_m"], block_height_m=p["block_height_m"],
                      barrier_x_m=p["barrier_x_m"])
    packing = DebrisSpec(diameters_m=tuple(p["diameters_m"]), mass_fractions=tuple(p["mass_fractions"]),
                         solid_fraction=p["solid_fraction"],
                         block_m=(channel.block_length_m, channel.block_height_m, channel.width_m),
                         seed=p["seed"])
    positive("grain_young_scale", p["grain_young_scale"])
    debris_material = dataclasses.replace(DEBRIS, young_Pa=DEBRIS.young_Pa * p["grain_young_scale"])
    wall_material = dataclasses.replace(WALL, young_Pa=WALL.young_Pa * p["grain_young_scale"])
    check_range("length_scale", p["length_scale"], 0.0, 1.0, lo_open=True)
    if p["net_similarity"] and p["length_scale"] == 1.0:
        raise ParameterError(f"net_similarity=True: preset {p['preset']!r} is at full scale (length_scale 1); "
                             f"the reduced presets are {sorted(k for k, v in PRESETS.items() if v.get('length_scale', 1.0) < 1)}")
    net_factor = p["length_scale"] ** 2 if p["net_similarity"] else 1.0
    wire = BondProperties(k_n_per_area_N_m3=p["bond_k_n_per_area_N_m3"] * net_factor,
                          sigma_c_Pa=p["bond_strength_Pa"] * net_factor,
                          tau_c_Pa=p["bond_strength_Pa"] * net_factor)
    barrier = Barrier(barrier_type=p["barrier_type"], single_wire=wire,
                      net_params=(("width_m", channel.width_m), ("height_m", p["barrier_height_m"]),
                                  ("x0_m", channel.barrier_x_m)),
                      breakage_max_interval_steps=p["breakage_interval_steps"],
                      breakage_sweep_interval_steps=p["breakage_sweep_interval_steps"],
                      settle_unbalanced_ratio=p["settle_unbalanced_ratio"],
                      node_inertia_scale=p["node_inertia_scale"])
    check_choice("fluid", p["fluid"], ("dry", "mixture"))
    fluid = coupling = None
    if p["fluid"] == "mixture":
        # surface tension off by default: the capillary length (2.7 mm) is far below the cells,
        # where it would only drive parasitic currents
        fluid = FluidSpec(cell_size_m=p["cell_size_m"], max_co=p["fluid_max_co"],
                          max_delta_t_s=p["fluid_max_delta_t_s"],
                          surface_tension_N_m=p["surface_tension_N_m"])
        coupling = Coupling(interval_steps=p["coupling_interval_steps"], drag=p["drag_law"],
                            drag_response=p["drag_response"],
                            porosity=p["porosity_method"], buoyancy=p["buoyancy_model"],
                            smoothing=p["smoothing_model"], smoothing_length_m=p["smoothing_length_m"],
                            force_interval=p["force_coupling_interval"],
                            fluid_step_within_tau_p=p["fluid_step_within_tau_p"])
    name = (f"debris_impact_{p['preset']}_{p['fluid']}_theta{p['slope_deg']:g}_phi{p['solid_fraction']:g}"
            f"_{p['barrier_type']}{p['tag']}")
    return Scene.in_channel(
        channel, name=name, barrier=barrier,
        debris=Debris(packing=packing, material=debris_material,
                      max_impact_speed_m_s=p["max_impact_speed_m_s"],
                      initial_velocity_m_s=(p["initial_speed_m_s"], 0.0, 0.0)),
        walls=Walls(material=wall_material), fluid=fluid, coupling=coupling,
        outputs=Outputs(h5_path=f"{p['out_dir']}/{name}.h5", report_interval_s=p["report_interval_s"],
                        snapshot_interval_s=p["snapshot_interval_s"],
                        flush_interval_wall_s=p["flush_interval_wall_s"]),
        run=RunControl(end_time_s=p["end_time_s"], dt_s=p["dt_s"], dt_safety=p["dt_safety"],
                       checkpoint_interval_s=p["checkpoint_interval_s"]))


def describe(built, case=None):
    """The scene's size, step and expected cost; ``case`` ("<preset> <fluid>") for the checks of
    whole runs of it (sim.cost.describe_cost)."""
    from .cost import describe_cost, fluid_steps_per_exchange
    end_time_s = built.scene.run.end_time_s
    steps = math.ceil(end_time_s / built.dt_s)
    grains = len(built.debris.ids)
    nodes = len(built.placed.body_ids)
    bonds = len(built.placed.bond_body_ids)
    coupled = built.coupling is not None
    cost = describe_cost(steps, grains, bonds, nodes, end_time_s,
                         exchanges=steps // built.coupling_interval_steps if coupled else 0,
                         cells=built.coupling.mesh.n_cells if coupled else 0,
                         fluid_steps=fluid_steps_per_exchange(built.coupling_interval_steps * built.dt_s,
                                                              built.fluid_spec.max_delta_t_s) if coupled else 1,
                         case=case)
    return (f"{grains} grains, {nodes} barrier nodes, {bonds} bonds; "
            f"dt = {built.dt_s:.3g} s (limit {built.dt_limit_s:.3g} s), {steps} steps, {cost}")