"""Pluggable reporters and the one dispatcher that gathers the state once per due step.

A reporter declares what it ``needs`` (quantities of ``State``) and its ``interval_s``; the
dispatcher, run by the PyRunner labelled ``reporters``, builds one lazily-filled ``State``
when any reporter is due and hands each due reporter a view of it holding only the time,
the step and what that reporter needs: the scene's description and its placed net are
quantities too. A quantity is read once per report step, and only if a due reporter reads
it; reading an undeclared one raises.
"""
import numpy as np

from barrier_builders import parallel_bond as pb

from barrier_builders.net import COMPONENTS

# how series/bonds' max_sigma_Pa and max_utilisation were read: files without the attribute
# took them from the breakage check's last read of each bond, spaced by its schedule
STRESSES_READ = "every bond at every report"


class State:
    """Snapshot of the simulation at one step; each quantity read from YADE on first use."""

    def __init__(self, built):
        from yade import O
        self._built = built
        self._cache = {}
        self.time_s = O.time
        self.iter = O.iter

    @classmethod
    def quantities(cls):
        return frozenset(k[len("_read_"):] for k in dir(cls) if k.startswith("_read_"))

    def __getattr__(self, key):
        if key.startswith("_"):
            raise AttributeError(key)
        if key not in self._cache:
            self._cache[key] = getattr(self, "_read_" + key)()
        return self._cache[key]

    def view(self, reporter):
        return StateView(self, reporter)

    def _read_scene(self):
        return self._built.scene

    def _read_placed(self):
        """The placed net (``barrier_builders.place.PlacedNet``): its bodies and bonds."""
        return self._built.placed

    def _read_grain_radii_m(self):
        return self._built.debris_radii_m

    def _read_bond_stresses_Pa(self):
        """(bond indices, sigma, tau) of Eq. 22 for the intact bonds now, from this report's read
        (``bond_read``); None for the wire law, whose bonds carry no moments."""
        if self._built.placed.law == "wire":
            return None
        idx, f_n, f_s, m_twist, m_bend = self.bond_read
        sigma, tau = pb.max_stresses(f_n, f_s, m_twist, m_bend, self._built.placed.bond_radius_m[idx])
        return idx, sigma, tau

    def _read_fluid_forces_on_nodes_N(self):
        """(N, 3) drag and buoyancy the fluid puts on the nodes now (held from the last
        exchange, with the per-step drag response's part at their velocities now); None in a
        dry scene."""
        c = self._built.coupling
        if c is None:
            return None
        if self._built.drag_response is None:
            return c.fluid_forces_on_nodes_N()
        ids = self._built.placed.body_ids
        return c.fluid_forces_on_nodes_N(self._built.debris.table.velocities(ids, self._all_read()))

    def _read_debris_split_kg(self):
        """(retained, in flight, passed) grain masses; retained: upstream of the barrier's
        installed line (``installed_line_x_m``)."""
        return self._built.debris.split(installed_line_x_m(self._built.placed), self._all_positions())

    def _read_debris_masses_kg(self):
        """(mass of every grain, the initial total)."""
        acc = self._built.debris
        return acc.masses, acc.initial_mass_kg

    def _read_initial_water_m3(self):
        """The block's pore water as the first exchange filled it; 0 in a dry scene."""
        c = self._built.coupling
        return c.initial_water_m3 if c is not None else 0.0

    def _read_water_volumes_m3(self):
        """(upstream, downstream) of the barrier line."""
        return self._built.coupling.water_volumes_m3(self._built.scene.channel.barrier_x_m)

    def _read_exchange_counts(self):
        """(clamped cells, bodies outside the mesh) at the last exchange."""
        last = self._built.coupling.last
        return (last.n_clamped, last.n_outside) if last is not None else (0, 0)

    def _read_coupling_wall_s(self):
        return dict(self._built.coupling.wall)

    def _read_run_cost(self):
        """(wall s, CPU s) of the run so far (``RunClock``), bodies, interactions the collider
        keeps, and those that are real (contacts and bonds)."""
        from yade import O
        clock, debris = self._built.clock, self._built.debris
        bodies = len(debris.table.ids) if debris is not None else sum(1 for b in O.bodies if b is not None)
        return clock.wall_s(), clock.cpu_s(), bodies, len(O.interactions), O.interactions.countReal()

    def _read_kinetic_energy_J(self):
        from yade import utils
        return utils.kineticEnergy()

    def _all_read(self):
        """Every body's position and displacement, read in bulk once per report (None without
        a body table)."""
        if "_all_read" not in self._cache:
            debris = self._built.debris
            self._cache["_all_read"] = debris.table.read_all() if debris is not None else None
        return self._cache["_all_read"]

    def _all_positions(self):
        read = self._all_read()
        return None if read is None else read[0]

    def _read_node_positions_m(self):
        from yade import O
        ids = self._built.placed.body_ids
        if self._built.debris is not None:
            return self._built.debris.table.positions(ids, self._all_positions())
        return np.array([tuple(O.bodies[int(i)].state.pos) for i in ids])

    def _read_node_displacements_m(self):
        return self.node_positions_m - self._built.placed.net.nodes

    def _read_bond_read(self):
        """(bond indices, F_n [N, <0 tension], |F_s|, |M_twist|, |M_bend|) of the intact bonds:
        one read of every bond, shared by the forces and the stresses."""
        reader = self._built.bond_reader
        reader.refresh_intact()
        return reader.read()

    def _read_bond_forces(self):
        """(bond indices, F_n [N, <0 tension], |F| [N]) of intact bonds."""
        idx, f_n, f_s, _, _ = self.bond_read
        return idx, f_n, self._built.bond_reader.magnitudes(f_n, f_s)

    def _read_debris_positions(self):
        return self._built.debris.positions(self._all_positions())

    def _read_debris_velocities(self):
        return self._built.debris.velocities(self._all_read())

    def _read_debris_forces_on_nodes_N(self):
        """(N, 3) force that debris grains put on each barrier node through contacts. Only
        contacts with a grain count: the bottom row touches the bed (a free node pushed into
        it, or a wall, carries force) and bonds join nodes; neither is debris."""
        from yade import O
        from scipy.spatial import cKDTree
        placed = self._built.placed
        grain = np.zeros(len(O.bodies), bool)
        grain[self._built.debris.ids] = True
        out = np.zeros((len(placed.body_ids), 3))
        _, grain_xyz = self.debris_positions
        if len(grain_xyz) == 0:
            return out
        # only a node within touching distance of a grain can have a contact with one
        reach_m = (placed.net.node_radius_m + float(self._built.debris_radii_m.max())) * (1 + 1e-9)
        distance, _ = cKDTree(grain_xyz).query(self.node_positions_m, distance_upper_bound=reach_m)
        for k in np.flatnonzero(np.isfinite(distance)):
            nid = int(placed.body_ids[k])
            for i in O.bodies[nid].intrs():
                if not i.isReal or not grain[i.id1 if i.id2 == nid else i.id2]:
                    continue
                f = i.phys.normalForce + i.phys.shearForce
                sign = 1.0 if i.id2 == nid else -1.0
                out[k, 0] += sign * f[0]
                out[k, 1] += sign * f[1]
                out[k, 2] += sign * f[2]
        return out

    def _read_anchor_reaction_N(self):
        from yade import utils
        ids = [int(i) for i in self._built.placed.anchor_body_ids]     # summed in C++, an axis a call
        return np.array([utils.sumForces(ids, axis) for axis in ((1, 0, 0), (0, 1, 0), (0, 0, 1))])


class StateView:
    """What one reporter sees of a State: ``time_s``, ``iter`` and its ``needs``."""

    def __init__(self, state, reporter):
        self._state = state
        self._reporter = reporter
        self.time_s, self.iter = state.time_s, state.iter

    def __getattr__(self, key):
        if key.startswith("_"):
            raise AttributeError(key)
        if key not in self._reporter.needs:
            raise AttributeError(f"reporter {self._reporter.name!r} reads {key!r}, which is not "
                                 f"in its needs {tuple(self._reporter.needs)}")
        return getattr(self._state, key)


class Reporter:
    name = "reporter"
    needs = ()

    def __init__(self, interval_s):
        self.interval_s = interval_s

    def report(self, state, writer):
        raise NotImplementedError

    def finish(self, state, writer):
        """Called once at the end of the run (snapshots, tables)."""

    def state(self):
        """What the reporter keeps between reports (None: nothing)."""
        return None

    def restore(self, state):
        pass


class EnergyReporter(Reporter):
    name = "energy"
    needs = ("kinetic_energy_J",)

    def report(self, state, writer):
        writer.append(self.name, "time_s", state.time_s, "s")
        writer.append(self.name, "kinetic_energy_J", state.kinetic_energy_J, "J")


class RunCostReporter(Reporter):
    """What the run has cost so far and what its cost follows: wall and CPU time, steps,
    bodies, interactions (all the collider keeps, and the real ones)."""
    name = "cost"
    needs = ("run_cost",)

    def report(self, state, writer):
        wall, cpu, bodies, interactions, real = state.run_cost
        g = self.name
        writer.append(g, "time_s", state.time_s, "s")
        writer.append(g, "steps", state.iter, "1")
        writer.append(g, "wall_s", wall, "s")
        writer.append(g, "cpu_s", cpu, "s")
        writer.append(g, "bodies", bodies, "1")
        writer.append(g, "interactions", interactions, "1")
        writer.append(g, "real_interactions", real, "1")


class AnchorReactionReporter(Reporter):
    """Sum of the forces that bonds put on the anchored nodes (their reaction is minus it)."""
    name = "anchors"
    needs = ("anchor_reaction_N",)

    def report(self, state, writer):
        writer.append(self.name, "time_s", state.time_s, "s")
        writer.append(self.name, "reaction_N", -np.asarray(state.anchor_reaction_N), "N")


def installed_bond_orientation(nodes_m, bonds):
    """+1 or -1 per bond (``bonds``: (M, 2) indices into ``nodes_m``, the installed node
    positions): the sign that turns the bond's axis from its first to its second end into the
    axis from its lower end to its upper end as installed (y up from the bed); a bond level
    with the bed points to larger z, then to larger x. It depends on the net's geometry only,
    never on which end is listed first or how the nodes are numbered."""
    d = nodes_m[bonds[:, 1]] - nodes_m[bonds[:, 0]]
    tol = 1e-9 * np.linalg.norm(d, axis=1)      # rounding of a level bond's coordinates
    sign = np.zeros(len(d))
    for axis in (1, 2, 0):
        undecided = sign == 0
        sign[undecided & (d[:, axis] > tol)] = 1.0
        sign[undecided & (d[:, axis] < -tol)] = -1.0
    return sign


def total_tensile_force_N(positions_m, bonds, f_n_N, orientation):
    """Eq. 24: |sum of the tensile bonds' force vectors|. A bond in tension (``f_n_N`` < 0)
    contributes |F_n| times its current unit axis from its installed lower end to its upper
    end (``orientation`` from ``installed_bond_orientation``), i.e. the pull it exerts on its
    upper end; bonds in compression do not count. The orientation is the installed net's, so
    a bond keeps its sense as it rotates during an impact and the sum does not depend on the
    numbering; for nets numbered level by level from the bed (the paper's YADE nets, and every
    builder here) it is the sum of YADE's own normal force vectors, up to the overall sign."""
    tension = f_n_N < 0
    if not np.any(tension):
        return 0.0
    b = bonds[tension]
    axis = positions_m[b[:, 1]] - positions_m[b[:, 0]]
    axis *= (orientation[tension] / np.linalg.norm(axis, axis=1))[:, None]
    return float(np.linalg.norm((-f_n_N[tension, None] * axis).sum(axis=0)))


class BondForceReporter(Reporter):
    """Total tensile force (Eq. 24, ``total_tensile_force_N``), Euclidean norm of all bond
    forces, per component, the largest bond force with its component and position, and the
    broken-bond count."""
    name = "bonds"
    needs = ("bond_forces", "node_positions_m", "placed", "bond_stresses_Pa")

    def __init__(self, interval_s):
        super().__init__(interval_s)
        self._installed = None      # every bond's ends, orientation and midpoint, found once

    def report(self, state, writer):
        placed = state.placed
        if self._installed is None:
            ends = np.searchsorted(placed.body_ids, placed.bond_body_ids)
            self._installed = (ends, installed_bond_orientation(placed.net.nodes, ends),
                               placed.net.bond_midpoints_m())
        all_ends, all_orientation, midpoints = self._installed
        idx, f_n, magnitude = state.bond_forces
        g = self.name
        writer.append(g, "time_s", state.time_s, "s")
        writer.append(g, "total_tensile_force_N",
                      total_tensile_force_N(state.node_positions_m, all_ends[idx], f_n, all_orientation[idx]), "N")
        writer.append(g, "total_force_N", np.sqrt(np.sum(magnitude**2)), "N")
        comp = placed.component[idx]
        for c, cname in enumerate(COMPONENTS):
            sel = comp == c
            n_all = int(np.count_nonzero(placed.component == c))
            if n_all:
                total = np.sqrt(np.sum(magnitude[sel]**2))
                writer.append(g, f"total_force_{cname}_N", total, "N")
                writer.append(g, f"mean_force_per_bond_{cname}_N", magnitude[sel].sum() / n_all, "N")
        for cable in range(placed.net.cable_count):
            sel = placed.cable_id[idx] == cable
            writer.append(g, f"cable_{cable + 1}_force_N", np.sqrt(np.sum(magnitude[sel]**2)), "N")
        k = int(np.argmax(magnitude)) if len(idx) else -1
        writer.append(g, "max_bond_force_N", magnitude[k] if k >= 0 else 0.0, "N")
        writer.append(g, "max_bond_component", comp[k] if k >= 0 else -1,
                      "index into attrs['components']")
        mid = midpoints[idx[k]] if k >= 0 else np.full(3, np.nan)
        writer.append(g, "max_bond_position_m", mid, "m")
        writer.append(g, "broken_bonds", len(placed.bond_body_ids) - len(idx), "1")
        stresses = state.bond_stresses_Pa
        if stresses is not None:    # Eq. 22's stresses of every intact bond now, against the strengths
            sidx, sigma, tau = stresses
            u = pb.utilisation(sigma, tau, placed.sigma_c_Pa[sidx], placed.tau_c_Pa[sidx])
            writer.append(g, "max_utilisation", float(u.max()) if len(u) else 0.0,
                          "1 (max of sigma/sigma_c, tau/tau_c over intact bonds; 1 breaks)")
            writer.append(g, "max_sigma_Pa", float(sigma.max()) if len(sigma) else 0.0, "Pa")
            writer.set_attr("stresses_read", STRESSES_READ, f"series/{g}")
        writer.set_attr("components", ",".join(COMPONENTS), f"series/{g}")


class NetDeformationReporter(Reporter):
    """Largest displacement along x, and the deformed net at the end (positions per node)."""
    name = "net"
    needs = ("node_displacements_m", "node_positions_m", "placed")

    def report(self, state, writer):
        d = state.node_displacements_m
        writer.append(self.name, "time_s", state.time_s, "s")
        writer.append(self.name, "max_elongation_x_m", np.max(d[:, 0]) if len(d) else 0.0, "m")
        writer.append(self.name, "max_displacement_m", np.max(np.linalg.norm(d, axis=1)) if len(d) else 0.0, "m")

    def finish(self, state, writer):
        net = state.placed.net
        writer.write_array("final/node_initial_positions_m", net.nodes, "m")
        writer.write_array("final/node_positions_m", state.node_positions_m, "m")
        writer.write_array("final/node_row", net.row, "1")
        writer.write_array("final/node_col", net.col, "half horizontal spacings")


class Dispatcher:
    """Called every step by the PyRunner ``reporters``; reports the due reporters from one State."""

    def __init__(self, built, reporters, writer, call_period_s):
        known = State.quantities()
        for r in reporters:
            unknown = sorted(set(r.needs) - known)
            if unknown:
                raise ValueError(f"reporter {r.name!r} needs {unknown}, not quantities of State; "
                                 f"valid: {sorted(known)}")
        self.built = built
        self.reporters = list(reporters)
        self.writer = writer
        self.next_due_s = [0.0] * len(self.reporters)
        self.slack_s = 0.5 * call_period_s   # due within half a call: no report slips a call
        self.reports = 0

    def __call__(self, force=False):
        from yade import O
        t = O.time
        due = [k for k, t_next in enumerate(self.next_due_s) if force or t >= t_next - self.slack_s]
        if not due:
            return
        state = State(self.built)
        for k in due:
            self.reporters[k].report(state.view(self.reporters[k]), self.writer)
            self.next_due_s[k] = t + self.reporters[k].interval_s
        self.reports += 1
        self.writer.maybe_flush()       # after whole reports only: every series equally long

    def state(self):
        return {"next_due_s": list(self.next_due_s), "reporters": [r.state() for r in self.reporters]}

    def restore(self, state):
        self.next_due_s = list(state["next_due_s"])
        for r, s in zip(self.reporters, state["reporters"]):
            r.restore(s)

    def finish(self):
        state = State(self.built)
        self(force=True)
        for r in self.reporters:
            r.finish(state.view(r), self.writer)


def two_ring_pairs(placed):
    """(i, j) local node pairs, j within two installed bonds of i (i itself included): the
    neighbourhood of a node's plane fit. One ring is not enough: 30 of Barrier I's 378 nodes
    (its vertical twists' ends) have collinear neighbours, whose plane is undetermined."""
    import scipy.sparse as sp
    n = len(placed.body_ids)
    local = np.searchsorted(placed.body_ids, placed.bond_body_ids)
    ring = sp.coo_matrix((np.ones(len(local)), (local[:, 0], local[:, 1])), shape=(n, n))
    ring = (ring + ring.T + sp.identity(n)).tocsr()
    two = (ring @ ring).tocoo()
    return two.row.astype(np.int64), two.col.astype(np.int64)


def node_normals(positions_m, pairs, nodes=None):
    """Unit normal of the deformed net at each of ``nodes`` (local indices, default all): the
    least-variance direction of the points ``pairs`` (``two_ring_pairs``) gives it (a local
    plane fit), oriented downstream (+x)."""
    centre, j = pairs
    i, n = centre, len(positions_m)
    if nodes is not None:                           # sorted, as np.flatnonzero gives them
        keep = np.isin(centre, nodes)
        centre, j = centre[keep], j[keep]
        i, n = np.searchsorted(nodes, centre), len(nodes)
    d = positions_m[j] - positions_m[centre]        # about the node: no cancellation
    count = np.bincount(i, minlength=n).astype(float)
    mean = np.stack([np.bincount(i, d[:, a], n) for a in range(3)], axis=1) / count[:, None]
    cov = np.empty((n, 3, 3))
    for a in range(3):
        for b in range(a, 3):
            cov[:, a, b] = cov[:, b, a] = np.bincount(i, d[:, a] * d[:, b], n) / count - mean[:, a] * mean[:, b]
    _, vecs = np.linalg.eigh(cov)
    normal = vecs[:, :, 0]
    normal *= np.where(normal[:, 0] < 0, -1.0, 1.0)[:, None]
    return normal


class ImpactReporter(Reporter):
    """The force debris (grains and water) exerts on the barrier (SPEC): on each node, its
    contact forces from grains plus, in a coupled scene, the drag and buoyancy the fluid
    puts on it (held from the last exchange), projected on the deformed net's local normal
    (``node_normals``) and summed over the nodes; also the resultant (unprojected) vector.
    Not impact: the nodes' contacts with the bed and walls, the bonds, the anchors' reactions
    and the nodes' weight."""
    name = "impact"
    needs = ("node_positions_m", "debris_forces_on_nodes_N", "fluid_forces_on_nodes_N", "placed")

    def __init__(self, interval_s):
        super().__init__(interval_s)
        self._pairs = None          # the installed net's neighbourhoods, found once

    def report(self, state, writer):
        f = state.debris_forces_on_nodes_N
        if state.fluid_forces_on_nodes_N is not None:     # the fluid pushes on the nodes too
            f = f + state.fluid_forces_on_nodes_N
        if self._pairs is None:
            self._pairs = two_ring_pairs(state.placed)
        loaded = np.flatnonzero(np.any(f != 0, axis=1))     # an unloaded node adds nothing
        normal = node_normals(state.node_positions_m, self._pairs, loaded)
        writer.append(self.name, "time_s", state.time_s, "s")
        writer.append(self.name, "impact_force_N", float(np.sum(np.einsum("ni,ni->n", f[loaded], normal))), "N")
        writer.append(self.name, "resultant_N", f.sum(axis=0), "N")
        writer.append(self.name, "loaded_nodes", len(loaded), "1")


def installed_line_x_m(placed):
    """Where the barrier was installed (anchored): the largest x of its nodes at placement.
    Grains upstream of it are retained, wherever torn-off nodes have travelled since."""
    return float(placed.net.nodes[:, 0].max()) if placed is not None else float("inf")


class DebrisReporter(Reporter):
    """Retained (upstream of ``installed_line_x_m``), in-flight and passed mass; mean velocity
    along x and y; the fastest grain; the grains' kinetic energy. Attributes: F_T = m_T g
    sin(theta) with m_T the total mass of the mixture (paper, Fig. 8): the grains plus, in a
    coupled scene, the water that fills the block's pores at the first exchange
    (``FluidCoupling.initial_water_m3``); ``F_T_grains_N`` the grains' part alone."""
    name = "debris"
    needs = ("debris_velocities", "debris_split_kg", "debris_masses_kg", "initial_water_m3", "scene")

    def report(self, state, writer):
        scene = state.scene
        retained, in_flight, passed = state.debris_split_kg
        masses, initial_kg = state.debris_masses_kg
        idx, vel = state.debris_velocities
        m = masses[idx]
        g = self.name
        writer.append(g, "time_s", state.time_s, "s")
        writer.append(g, "retained_mass_kg", retained, "kg")
        writer.append(g, "in_flight_mass_kg", in_flight, "kg")
        writer.append(g, "passed_mass_kg", passed, "kg")
        writer.append(g, "retained_fraction", retained / initial_kg, "1")
        writer.append(g, "mean_velocity_x_m_s", float(vel[:, 0].mean()) if len(idx) else 0.0, "m/s")
        writer.append(g, "mean_velocity_y_m_s", float(vel[:, 1].mean()) if len(idx) else 0.0, "m/s")
        speed = np.linalg.norm(vel, axis=1)
        writer.append(g, "max_speed_m_s", float(speed.max()) if len(idx) else 0.0, "m/s")
        writer.append(g, "kinetic_energy_J", float(0.5 * np.sum(m * speed**2)), "J")
        writer.set_attr("initial_mass_kg", initial_kg, f"series/{g}")
        water_kg = (scene.fluid.water.rho_kg_m3 * state.initial_water_m3
                    if scene.fluid is not None else 0.0)
        writer.set_attr("water_mass_kg", water_kg, f"series/{g}")
        if scene.channel is not None:
            theta = np.radians(scene.channel.slope_deg)
            g_sin_N_kg = float(np.linalg.norm(scene.gravity_m_s2)) * np.sin(theta)
            writer.set_attr("F_T_N", (initial_kg + water_kg) * g_sin_N_kg, f"series/{g}")
            writer.set_attr("F_T_grains_N", initial_kg * g_sin_N_kg, f"series/{g}")


class FluidReporter(Reporter):
    """Water upstream and downstream of the barrier line, clamped cells, grains outside the
    mesh, and the coupling's wall-time shares so far."""
    name = "fluid"
    needs = ("water_volumes_m3", "initial_water_m3", "exchange_counts", "coupling_wall_s")

    def report(self, state, writer):
        upstream, downstream = state.water_volumes_m3
        clamped, outside = state.exchange_counts
        g = self.name
        writer.append(g, "time_s", state.time_s, "s")
        writer.set_attr("initial_water_m3", state.initial_water_m3, f"series/{g}")
        writer.append(g, "water_upstream_m3", upstream, "m^3")
        writer.append(g, "water_downstream_m3", downstream, "m^3")
        writer.append(g, "clamped_cells", clamped, "1")
        writer.append(g, "bodies_outside_mesh", outside, "1")
        for key, value in state.coupling_wall_s.items():
            writer.append(g, f"wall_{key}", value, "s")


class SnapshotReporter(Reporter):
    """Grains (positions, radii, velocities), nodes, and intact bonds with their forces."""
    name = "snapshots"
    needs = ("debris_positions", "debris_velocities", "node_positions_m", "bond_forces", "grain_radii_m",
             "placed")

    def __init__(self, interval_s):
        super().__init__(interval_s)
        self.count = 0

    def state(self):
        return {"count": self.count}

    def restore(self, state):
        self.count = state["count"]

    def report(self, state, writer):
        base = f"snapshots/{self.count:05d}"
        idx, pos = state.debris_positions
        _, vel = state.debris_velocities
        writer.write_array(f"{base}/grain_positions_m", pos, "m", time_s=state.time_s)
        writer.write_array(f"{base}/grain_radii_m", state.grain_radii_m[idx], "m")
        writer.write_array(f"{base}/grain_velocities_m_s", vel, "m/s")
        placed = state.placed
        if placed is not None:
            writer.write_array(f"{base}/node_positions_m", state.node_positions_m, "m")
            bidx, _, magnitude = state.bond_forces
            writer.write_array(f"{base}/bond_nodes", np.searchsorted(placed.body_ids, placed.bond_body_ids[bidx]),
                               "1")
            writer.write_array(f"{base}/bond_force_N", magnitude, "N")
        self.count += 1
