"""A cheap check every k steps (PyRunner ``watchdog``) that stops a run going wrong, naming
what, where and when; ``run()`` then saves that state apart (``sim.checkpoint.paths(scene,
"postmortem")``, never over the last checkpoint) and closes the HDF5 file intact.

Checks
- non-finite values: the kinetic energy (a sum over all bodies: NaN or inf if any velocity
  is) and every body's position (bulk, ``utils.coordsAndDisplacements``);
- runaway kinetic energy: above ``energy_bound_J``, by default 10 x (the kinetic energy at
  the start + the work gravity can do on all bodies falling the domain's height + the work
  of the point loads over the domain's size): no physical process in the scene can exceed
  the energy put in, so 10 x that bound is a blow-up, not physics;
- bodies escaping through closed walls: a grain centre below the bed, upstream of the left
  end or outside the side walls by more than its radius.
"""
import math

import numpy as np


class WatchdogError(RuntimeError):
    """The run went wrong; the message says what, where and when."""


class Watchdog:
    def __init__(self, built, interval_steps=1000, energy_bound_J=None):
        self.built = built
        self.interval_steps = interval_steps
        self.error = None
        self.energy_bound_J = energy_bound_J if energy_bound_J is not None else self.default_bound(built)
        self.checks = 0

    @staticmethod
    def default_bound(built):
        from yade import O, utils
        scene = built.scene
        g = float(np.linalg.norm(scene.gravity_m_s2))
        mass = sum(b.state.mass for b in O.bodies if b is not None and b.dynamic)
        size = 10.0
        if scene.channel is not None:
            c = scene.channel
            size = math.sqrt(c.length_m**2 + c.height_m**2 + c.width_m**2)
        loads = sum(float(np.linalg.norm(l.force_N)) * len(l.points_m) for l in scene.point_loads)
        return 10.0 * (utils.kineticEnergy() + mass * g * size + loads * size) + 1e-9

    def _fail(self, what):
        from yade import O
        self.error = WatchdogError(f"watchdog at t = {O.time:.6g} s (step {O.iter}): {what}")
        O.pause()

    def __call__(self):
        from yade import O, utils
        self.checks += 1
        ke = utils.kineticEnergy()
        if not math.isfinite(ke):
            return self._fail(f"non-finite kinetic energy ({ke}): a velocity is NaN or infinite")
        if ke > self.energy_bound_J:
            return self._fail(f"kinetic energy {ke:.4g} J above the bound {self.energy_bound_J:.4g} J "
                              "(10 x the energy the scene can supply): the run is blowing up")
        acc = self.built.debris
        if acc is not None:         # one bulk read for both checks
            xyz = acc.table.all_positions()
        else:
            xyz = np.column_stack([np.asarray(utils.coordsAndDisplacements(a)[0]) for a in range(3)])
        if not np.all(np.isfinite(xyz)):
            ids = [b.id for b in O.bodies if b is not None]     # the rows' order
            bad = ids[int(np.flatnonzero(~np.all(np.isfinite(xyz), axis=1))[0])]
            return self._fail(f"body {bad} has a non-finite position")
        if acc is not None and self.built.scene.walls is not None:
            idx, pos = acc.positions(xyz)
            r = self.built.debris_radii_m[idx]
            faces = self.built.scene.walls.faces
            width, length = self.built.scene.channel.width_m, self.built.scene.channel.length_m
            checks = {"bed": pos[:, 1] < -r, "left": pos[:, 0] < -r,
                      "side_near": pos[:, 2] < -r, "side_far": pos[:, 2] > width + r,
                      "end": pos[:, 0] > length + r}
            for face in faces:
                out = np.flatnonzero(checks[face])
                if len(out):
                    k = idx[out[0]]
                    return self._fail(f"grain {int(acc.ids[k])} escaped through the {face} wall "
                                      f"at {np.round(pos[out[0]], 4).tolist()} m")
