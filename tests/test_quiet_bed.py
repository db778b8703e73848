"""Tier 2: a quiet bed (issue 16). Grains settled dry on the floor of a closed tank (F3 a wall,
``TANK_FACES``), then water over them to 0.15 m above the bed, the grains free to creep: at
every exchange the water fraction stays in [0, 1] (the solver stops past 1e-6), the water
volume stays what it was, and the grains' net vertical fluid force is Archimedes' (the drag of
creeping grains nets to nothing). The pore pressure (p_rgh over the wet cells, uniform in
still water) stays within 2 % of rho g h at every exchange with the `caps` porosity, whose
eps_f moves continuously with the grains; with `divided` a single sample of a big grain
crossing a face steps a 0.15 m cell's eps_f by 1.6e-4 in one exchange, and the water's
inertia answers with a pulse of 1-4 % of rho g h (printed, not asserted)."""
import dataclasses
import os

import numpy as np
import pytest

pytest.importorskip("yade")

import fluid
from base.debris import Debris, DebrisSpec, LooseSphere
from base.fluid import FluidSpec
from base.geometry import Channel
from base.materials import DEBRIS, WALL
from base.scene import TANK_FACES, Coupling, Outputs, RunControl, Scene, Walls
from sim.build import build

if not fluid.solver_built():
    pytestmark = pytest.mark.skipif(not os.environ.get("CI"), reason="solver not built (make setup)")

LENGTH_M, WIDTH_M, HEIGHT_M = 0.6, 0.6, 0.9
BED_M, WATER_M = 0.45, 0.6
DRY_SETTLE_S, WET_S = 0.6, 1.2
GRAIN_YOUNG_SCALE = 0.1          # the study and design presets' grains


def settled_bed():
    """The bed's spheres after DRY_SETTLE_S on the tank's floor."""
    from yade import O
    mat = dataclasses.replace(DEBRIS, young_Pa=DEBRIS.young_Pa * GRAIN_YOUNG_SCALE)
    walls = Walls(faces=TANK_FACES, material=dataclasses.replace(WALL, young_Pa=WALL.young_Pa * GRAIN_YOUNG_SCALE))
    ch = Channel(length_m=LENGTH_M, width_m=WIDTH_M, height_m=HEIGHT_M, slope_deg=0.0, block_length_m=LENGTH_M,
                 block_height_m=BED_M, barrier_x_m=LENGTH_M)
    dry = Scene.in_channel(ch, name="bed", walls=walls, run=RunControl(end_time_s=DRY_SETTLE_S),
                           debris=Debris(packing=DebrisSpec(solid_fraction=0.55, block_m=(LENGTH_M, BED_M, WIDTH_M)),
                                         material=mat, max_impact_speed_m_s=1.0))
    built = build(dry)
    O.run(int(DRY_SETTLE_S / O.dt), True)
    spheres = tuple(LooseSphere(tuple(O.bodies[int(i)].state.pos), O.bodies[int(i)].shape.radius)
                    for i in built.debris.ids)
    return spheres, mat, walls


PRESSURE_TOLERANCE = {"caps": 0.02, "divided": None}


@pytest.mark.parametrize("porosity", ["caps", "divided"])
def test_a_bed_under_still_water_keeps_alpha_bounded_the_water_and_archimedes(tmp_path, porosity):
    from yade import O
    spheres, mat, walls = settled_bed()
    ch = Channel(length_m=LENGTH_M, width_m=WIDTH_M, height_m=HEIGHT_M, slope_deg=0.0, block_length_m=LENGTH_M,
                 block_height_m=WATER_M, barrier_x_m=LENGTH_M)
    scene = Scene.in_channel(ch, name="quiet_bed", walls=walls, fluid=FluidSpec(), coupling=Coupling(porosity=porosity),
                             debris=Debris(spheres=spheres, material=mat, max_impact_speed_m_s=1.0),
                             outputs=Outputs(h5_path=str(tmp_path / "bed.h5")), run=RunControl(end_time_s=WET_S))
    built = build(scene)
    c = built.coupling
    rho_w = scene.fluid.water.rho_kg_m3
    g = -scene.gravity_m_s2[1]
    volume = c.mesh.cell_volume_m3
    water0 = None
    worst_p, worst_alpha, worst_archimedes = 0.0, 0.0, 0.0
    n = len(built.debris.ids)
    while O.time < WET_S - 1e-9:
        O.run(built.coupling_interval_steps, True)
        assert c.error is None, c.error
        if c.exchanges < 2:          # the first answer is of the step from t = 0
            continue
        alpha = c.alpha
        worst_alpha = max(worst_alpha, -alpha.min(), alpha.max() - 1.0)
        water = float(np.sum(alpha * c.fluid_eps_f) * volume)
        water0 = water if water0 is None else water0
        assert abs(water / water0 - 1) < 1e-9, (O.time, water, water0)
        ex = c.last
        buoyancy = ex.buoyancy_N[:n, 1].sum()
        net = (ex.drag_N + ex.buoyancy_N)[:n, 1].sum()
        worst_archimedes = max(worst_archimedes, abs(net / buoyancy - 1))
        wet = alpha > 0.999
        p_rgh = c.last_fluid.p_rgh[wet]
        worst_p = max(worst_p, float(np.abs(p_rgh - np.median(p_rgh)).max()) / (rho_w * g * WATER_M))
    c.stop()
    built.writer.close()
    print(f"\nquiet bed, {porosity}: alpha beyond [0, 1] by {worst_alpha:.2e}, net fluid force / "
          f"Archimedes - 1 up to {worst_archimedes:.2e}, p_rgh spread in the wet cells up to "
          f"{worst_p:.4f} rho g h")
    assert worst_alpha <= scene.fluid.alpha_bound_tolerance
    assert worst_archimedes < 0.01
    if PRESSURE_TOLERANCE[porosity] is not None:
        assert worst_p <= PRESSURE_TOLERANCE[porosity]
