"""Debris in YADE: putting the grains in, and the channel's walls (the accounting of where
they go is ``sim.engines.removal``)."""
import numpy as np


def add_walls(channel, walls, material_id):
    """Infinite planes at the named faces (bed y=0, left x=0, sides z=0 and z=W, end x=L3);
    their ids."""
    from yade import utils
    from yade import O
    where = {"bed": ((0, 0, 0), 1), "left": ((0, 0, 0), 0),
             "side_near": ((0, 0, 0), 2), "side_far": ((0, 0, channel.width_m), 2),
             "end": ((channel.length_m, 0, 0), 0)}
    ids = {}
    for face in walls.faces:
        pos, axis = where[face]
        ids[face] = O.bodies.append(utils.wall(pos, axis, material=material_id))
    return ids


def add_grains(debris, material_id):
    """Append the packing's and the loose spheres' grains; return (ids, masses_kg)."""
    from yade import O, Vector3, utils
    centres, radii, vels = [], [], []
    if debris.packing is not None:
        from .packing import make_packing
        pk = make_packing(debris.packing)
        centres.append(np.asarray(pk.centres_m))
        radii.append(np.asarray(pk.radii_m))
        vels.append(np.tile(np.asarray(debris.initial_velocity_m_s, float), (len(pk.radii_m), 1)))
    if debris.spheres:
        centres.append(np.array([s.centre_m for s in debris.spheres], float))
        radii.append(np.array([s.radius_m for s in debris.spheres], float))
        vels.append(np.array([s.velocity_m_s for s in debris.spheres], float))
    centres, radii, vels = np.concatenate(centres), np.concatenate(radii), np.concatenate(vels)
    ids = np.array(O.bodies.append([utils.sphere(tuple(c), float(r), material=material_id)
                                    for c, r in zip(centres, radii)]), dtype=np.int64)
    for i, v in zip(ids, vels):
        if np.any(v):
            O.bodies[int(i)].state.vel = Vector3(*v)
    masses = np.array([O.bodies[int(i)].state.mass for i in ids])
    return ids, masses
