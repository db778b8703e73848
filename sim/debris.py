"""Debris in YADE: putting the grains in, the channel's walls, and the mass accounting.

Every debris grain is, at any report, exactly one of: retained (upstream of the line where
the barrier was installed, ``sim.reporters.installed_line_x_m``, or anywhere upstream of the
channel end without a barrier), in flight
(downstream of that, still in the domain) or passed (removed at F3 or F4). The three masses
add up to the initial mass by construction: each grain's mass is counted once.
"""
import math

import numpy as np


def add_walls(channel, walls, material_id):
    """Infinite planes at the named faces (bed y=0, left x=0, sides z=0 and z=W); their ids."""
    from yade import utils
    from yade import O
    where = {"bed": ((0, 0, 0), 1), "left": ((0, 0, 0), 0),
             "side_near": ((0, 0, 0), 2), "side_far": ((0, 0, channel.width_m), 2)}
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


class DebrisAccounting:
    """Removes grains that leave through F3 or F4 (PyRunner ``debris_removal``) and keeps
    the passed mass; ``split`` partitions the initial mass at any time."""

    def __init__(self, channel, ids, masses, table):
        self.channel = channel
        self.table = table
        self.ids = np.asarray(ids)
        self.masses = np.asarray(masses)
        self.alive = np.ones(len(ids), bool)
        self.initial_mass_kg = float(self.masses.sum())
        self.passed_mass_kg = 0.0
        self.passed_count = {"F3": 0, "F4": 0}

    def positions(self):
        idx = np.flatnonzero(self.alive)
        return idx, self.table.positions(self.ids[idx])

    def velocities(self):
        idx = np.flatnonzero(self.alive)
        return idx, self.table.velocities(self.ids[idx])

    def __call__(self):
        idx, pos = self.positions()
        out_end = pos[:, 0] > self.channel.length_m
        out_top = pos[:, 1] > self.channel.height_m
        gone = idx[out_end | out_top]
        self.table.erase(self.ids[gone])
        self.alive[gone] = False
        self.passed_mass_kg += float(self.masses[gone].sum())
        self.passed_count["F3"] += int(np.count_nonzero(out_end))
        self.passed_count["F4"] += int(np.count_nonzero(out_top & ~out_end))

    def split(self, retained_below_x_m=math.inf):
        """(retained, in_flight, passed) masses in kg; retained: x < ``retained_below_x_m``."""
        idx, pos = self.positions()
        upstream = pos[:, 0] < retained_below_x_m
        retained = float(self.masses[idx[upstream]].sum())
        in_flight = float(self.masses[idx[~upstream]].sum())
        return retained, in_flight, self.passed_mass_kg
