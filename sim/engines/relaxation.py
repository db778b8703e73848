"""Dynamic relaxation (``RunControl.relaxation = "mass_scaled"``, and the net's settling):
masses scaled to the nodes' stiffness, kinetic damping, and the check that the run is at rest."""
import math

import numpy as np

from ..bonds import bond_stiffness_table


class StaticCheck:
    """Pause the run once it has met the run's static criteria at two consecutive checks."""

    def __init__(self, built, run):
        self.built, self.run, self.below = built, run, 0
        self.kinetic_energy_J = self.unbalanced_ratio = math.inf

    def state(self):                       # rest is two checks in a row
        return {"below": self.below}

    def restore(self, state):
        self.below = state["below"]

    def __call__(self):
        from yade import O, utils
        self.kinetic_energy_J = utils.kineticEnergy()
        self.unbalanced_ratio = utils.unbalancedForce()
        ok = ((self.run.static_kinetic_energy_J <= 0 or self.kinetic_energy_J < self.run.static_kinetic_energy_J)
              and (self.run.static_unbalanced_ratio <= 0 or self.unbalanced_ratio < self.run.static_unbalanced_ratio))
        self.below = self.below + 1 if ok else 0
        if self.below >= 2:
            self.built.static_reached = True
            O.pause()


class KineticDamping:
    """Dynamic relaxation's kinetic damping: whenever the kinetic energy drops after a rise,
    the motion has passed an energy peak; it is taken back one step and stopped there.

    It runs before ``newton``, where YADE holds the forces F(x_n) and the half-step velocities
    v_(n-1/2). Leap-frog conserves, per mode of frequency omega, H = v_(n-1/2)^2 / 2 +
    omega^2 x_(n-1) x_n / 2 >= (1 - (omega dt / 2)^2) omega^2 x^2 / 2 at every point x of the
    motion, with equality for a motion at rest at x (v_(n-1/2) = -(dt/2) F(x)/m). So the stop:
    step n reverses the velocities (v_(n+1/2) = -v_(n-1/2): newton takes the nodes back to
    x_(n-1), the point nearest the peak, with H unchanged), step n+1 sets v = -(dt/2) F/m
    there (H drops to its least value at that point). Setting v = 0 instead starts each mode
    from x_(n-1) = x_n, which adds up to (omega dt)^2 / 2 of its energy to H when the mode moves
    outward; the peaks, found from the energy, catch the stiff modes moving outward, and near
    the step's bound that pumped them until the net blew up (tests/test_static_nets.py)."""

    def __init__(self, body_ids):
        self.body_ids = [int(i) for i in body_ids]
        self.last_J = 0.0
        self.resets = 0
        self.stopping = False

    def state(self):                       # a stop spans two steps; the peak search, one
        return {"last_J": self.last_J, "stopping": self.stopping, "resets": self.resets}

    def restore(self, state):
        self.last_J, self.stopping, self.resets = state["last_J"], state["stopping"], state["resets"]

    def __call__(self):
        from yade import O, utils
        dt = O.dt
        if self.stopping:                   # at x_(n-1): at rest there, symmetric in time
            for i in self.body_ids:
                st = O.bodies[i].state
                st.vel = O.forces.f(i) * (-0.5 * dt / st.mass)
                st.angVel = O.forces.t(i) * (-0.5 * dt / st.inertia[0])   # spheres: isotropic
            self.stopping, self.last_J = False, 0.0
            return
        ke = utils.kineticEnergy()
        if ke < self.last_J:                # newton makes v_(n+1/2) = -v_(n-1/2)
            for i in self.body_ids:
                st = O.bodies[i].state
                st.vel = -st.vel - O.forces.f(i) * (dt / st.mass)
                st.angVel = -st.angVel - O.forces.t(i) * (dt / st.inertia[0])
            self.stopping = True
            self.resets += 1
        else:
            self.last_J = ke


def scale_masses_for_relaxation(placed, gravity_m_s2):
    """Dynamic relaxation: give each free node mass and inertia proportional to its own
    translational and rotational stiffness, so one step suits every node; hold the true
    weights as permanent forces (gravity then leaves NewtonIntegrator)."""
    from yade import O, Vector3
    ids = placed.body_ids
    free = ~placed.net.anchored
    local = np.searchsorted(ids, placed.bond_body_ids)
    k = bond_stiffness_table(placed)
    arm = 0.5 * placed.initial_length_m
    k_shear = k[:, 1]
    k_trans = np.zeros(len(ids))
    k_rot = np.zeros(len(ids))
    for end in (0, 1):
        np.add.at(k_trans, local[:, end], k[:, 0] + 2 * k_shear)
        np.add.at(k_rot, local[:, end], 2 * (k_shear * arm**2 + k[:, 2]) + k[:, 3])
    g = np.asarray(gravity_m_s2, float)  # masses below are for a step of order 1 (fictitious) s
    for n in np.flatnonzero(free):
        st = O.bodies[int(ids[n])].state
        O.forces.setPermF(int(ids[n]), Vector3(*(st.mass * g)))
        st.mass = k_trans[n]
        st.inertia = Vector3(*([k_rot[n]] * 3))
