"""A quiet bed (issue 16): grains settled dry on the floor of a closed tank (F3 a wall,
``TANK_FACES``), then still water to 0.15 m above the bed, the grains free to creep, 0.15 m
cells (the presets'). What a retained deposit behind the barrier is.

In still water the pore pressure p_rgh is uniform over the wet cells, the water volume is
constant, alpha stays in [0, 1], and the grains' net vertical fluid force is Archimedes' (the
drag of creeping grains nets to nothing). ``run`` measures how far a coupling setting gets
from each, at every exchange; tests/test_quiet_bed.py holds them to theory and
bench/quiet_bed.py records them for every porosity method."""
import dataclasses

import numpy as np

from base.debris import Debris, DebrisSpec, LooseSphere
from base.fluid import FluidSpec
from base.geometry import Channel
from base.materials import DEBRIS, WALL
from base.scene import TANK_FACES, Coupling, Outputs, RunControl, Scene, Walls

LENGTH_M, WIDTH_M, HEIGHT_M = 0.6, 0.6, 0.9
BED_M, WATER_M = 0.45, 0.6
DRY_SETTLE_S, WET_S = 0.6, 1.2
GRAIN_YOUNG_SCALE = 0.1          # the study and design presets' grains


def _channel(block_height_m):
    return Channel(length_m=LENGTH_M, width_m=WIDTH_M, height_m=HEIGHT_M, slope_deg=0.0, block_length_m=LENGTH_M,
                   block_height_m=block_height_m, barrier_x_m=LENGTH_M)


def settled_bed():
    """(spheres, grain material, walls): the bed after DRY_SETTLE_S on the tank's floor."""
    from yade import O

    from .build import build
    mat = dataclasses.replace(DEBRIS, young_Pa=DEBRIS.young_Pa * GRAIN_YOUNG_SCALE)
    walls = Walls(faces=TANK_FACES, material=dataclasses.replace(WALL, young_Pa=WALL.young_Pa * GRAIN_YOUNG_SCALE))
    dry = Scene.in_channel(_channel(BED_M), name="bed", walls=walls, run=RunControl(end_time_s=DRY_SETTLE_S),
                           debris=Debris(packing=DebrisSpec(solid_fraction=0.55, block_m=(LENGTH_M, BED_M, WIDTH_M)),
                                         material=mat, max_impact_speed_m_s=1.0))
    built = build(dry)
    O.run(int(DRY_SETTLE_S / O.dt), True)
    spheres = tuple(LooseSphere(tuple(O.bodies[int(i)].state.pos), O.bodies[int(i)].shape.radius)
                    for i in built.debris.ids)
    return spheres, mat, walls


def wet_scene(bed, h5_path, coupling=Coupling()):
    """The settled ``bed`` (settled_bed()) under WATER_M of still water, for WET_S."""
    spheres, mat, walls = bed
    return Scene.in_channel(_channel(WATER_M), name="quiet_bed", walls=walls, fluid=FluidSpec(), coupling=coupling,
                            debris=Debris(spheres=spheres, material=mat, max_impact_speed_m_s=1.0),
                            outputs=Outputs(h5_path=str(h5_path)), run=RunControl(end_time_s=WET_S))


def run(scene):
    """Run the wet ``scene`` (wet_scene()) and return, over every exchange after the first:
    pressure (largest |p_rgh - median| over the wet cells / rho g h), alpha (largest excursion
    beyond [0, 1]), water (largest |V / V0 - 1|), archimedes (largest |net vertical fluid force /
    buoyancy - 1|), exchanges, and error (the coupling's, None when it ran through)."""
    from yade import O

    from .build import build
    built = build(scene)
    c = built.coupling
    rho_g_h = scene.fluid.water.rho_kg_m3 * -scene.gravity_m_s2[1] * WATER_M
    volume = c.mesh.cell_volume_m3
    n = len(built.debris.ids)
    out = dict(pressure=0.0, alpha=0.0, water=0.0, archimedes=0.0, exchanges=0, error=None)
    water0 = None
    try:
        while O.time < WET_S - 1e-9:
            O.run(built.coupling_interval_steps, True)
            if c.error is not None:
                out["error"] = str(c.error)
                break
            if c.exchanges < 2:          # the first answer is of the step from t = 0
                continue
            alpha = c.alpha
            out["alpha"] = max(out["alpha"], float(-alpha.min()), float(alpha.max() - 1.0))
            water = float(np.sum(alpha * c.fluid_eps_f) * volume)
            water0 = water if water0 is None else water0
            out["water"] = max(out["water"], abs(water / water0 - 1))
            ex = c.last
            buoyancy = ex.buoyancy_N[:n, 1].sum()
            net = (ex.drag_N + ex.buoyancy_N)[:n, 1].sum()
            out["archimedes"] = max(out["archimedes"], float(abs(net / buoyancy - 1)))
            p_rgh = c.last_fluid.p_rgh[alpha > 0.999]
            out["pressure"] = max(out["pressure"], float(np.abs(p_rgh - np.median(p_rgh)).max()) / rho_g_h)
        out["exchanges"] = c.exchanges
    finally:
        c.stop()
        built.writer.close()
    return out
