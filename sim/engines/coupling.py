"""The fluid in a YADE scene: the OpenFOAM solver as a persistent process, exchanged with every
``Coupling.interval_steps`` DEM steps (PyRunner ``fluid_coupling``, before ``newton``).

Each exchange at time t, for the grains and the barrier nodes (bonds see no fluid):
  1. the solver's U, alpha, p, grad p at t (the answer to the step handed to it at the
     previous exchange);
  2. positions, velocities and radii in bulk;
  3. eps_f, Ksl, Us per cell and each body's drag + buoyancy from that fluid state
     (``coupling.exchange``: the fluid gets exactly minus the drag);
  4. the solver is handed its step to t + interval with those fields, and runs it while the
     DEM steps to there (nothing in between needs its answer);
  5. each body's force is held (``O.forces.setPermF``) until the next exchange; with
     ``coupling.drag_response`` "per_step" the drag's response to the body's own velocity
     is taken out of it and applied by YADE every step instead (``drag_response``), and the
     fluid gets what that gave beyond the held drag at the next exchange.
Held, the drag is explicit over the interval: ``check_interval`` refuses, at build and before the
solver starts, an interval beyond its stability limit (2 tau_p, ``coupling.drag
.relaxation_time_s``) unless ``Coupling.force_interval``, and warns above tau_p. A solver
that dies or stops answering raises ``FluidSolverError`` (with its last log lines) within
seconds; the run pauses and ``run()`` re-raises it.
"""
import dataclasses
import math
import warnings

import numpy as np

from base.constants import sphere_volume_m3
from base.host import threads
from base.validate import ParameterError

# the densest cell the interval check assumes, at least: a random packing's interior; a
# packed block's own reachable density (sim.packing.estimated_max_solid_fraction) when higher
# (0.635 for the paper's block, which shortens tau_p by 14 %)
EPS_P_DENSE = 0.6
# the longest automatic coupling interval (the presets' fixed one before model-B drag)
MAX_AUTO_INTERVAL_STEPS = 100
# the solver's niceness where YADE runs more than one OpenMP thread: the solver then shares their
# cores, and a thread it holds off stalls the others at every barrier (bench/solver_niceness.py)
SOLVER_NICENESS_BESIDE_THREADS = 10


def solver_niceness(omp_threads):
    """What the solver's niceness is raised by beside ``omp_threads`` YADE threads."""
    return SOLVER_NICENESS_BESIDE_THREADS if omp_threads > 1 else 0


def cell_volume_m3(scene):
    """Volume of one cell of the scene's channel mesh (fluid.case.channel_cells)."""
    from fluid.case import channel_cells
    ch = scene.channel
    return ch.length_m * ch.height_m * ch.width_m / math.prod(channel_cells(ch, scene.fluid.cell_size_m))


def densest_cell_solid_fraction(scene, built):
    """max(EPS_P_DENSE, the packed block's reachable density), or all the particles' volume
    in one cell if that is less."""
    cell_m3 = cell_volume_m3(scene)
    radii = [built.debris_radii_m]
    if built.placed is not None:
        radii.append(np.full(len(built.placed.body_ids), scene.barrier.node.radius_m))
    solid_m3 = float(np.sum(sphere_volume_m3(np.concatenate(radii))))
    dense = EPS_P_DENSE
    if scene.debris is not None and scene.debris.packing is not None:
        from base.debris import estimated_max_solid_fraction
        dense = max(dense, estimated_max_solid_fraction(scene.debris.packing))
    return min(dense, solid_m3 / cell_m3)


def _dragged_kinds(scene, built):
    """(density, diameter) of the bodies the fluid drags at the extremes: the smallest and
    the largest grain, and a barrier node."""
    rho = scene.debris.material.density_kg_m3
    radii = built.debris_radii_m
    kinds = [(rho, 2.0 * float(radii.min())), (rho, 2.0 * float(radii.max()))]
    if built.placed is not None:
        kinds.append((scene.barrier.node.density_kg_m3, 2.0 * scene.barrier.node.radius_m))
    return kinds


def _shortest_tau_s(scene, built, rho_kg_m3, d_m):
    from coupling.drag import shortest_relaxation_time_s as shortest
    water = scene.fluid.water
    return shortest(rho_kg_m3, d_m, water.mu_Pa_s, water.rho_kg_m3, scene.coupling.drag,
                    densest_cell_solid_fraction(scene, built), scene.debris.max_impact_speed_m_s)


def shortest_relaxation_time_s(scene, built):
    """The shortest slip relaxation time tau_p [s] of any body the fluid drags: the smallest
    grain (debris density) and a barrier node (node density), in water (its density and
    viscosity give the most drag of any water-air mixture), at the solid fraction of the
    densest cell (densest_cell_solid_fraction) and slips up to debris.max_impact_speed_m_s,
    the fastest relative speed the scene expects."""
    return min(_shortest_tau_s(scene, built, rho, d) for rho, d in _dragged_kinds(scene, built))


def drag_response_for(scene, built, dt_s):
    """The per-step drag response (``sim.engines.drag_response``) of a scene with
    ``coupling.drag_response`` "per_step", else None: its levels of nu = b / (6 pi r) from the
    largest response any dragged body can have (m / its shortest tau_p) down to the smallest
    that is not held alone (MIN_RESPONSE m over the interval)."""
    from .drag_response import MIN_RESPONSE, DragResponse, response_levels
    if scene.coupling.drag_response != "per_step":
        return None
    interval_s = built.coupling_interval_steps * dt_s
    top, bottom = 0.0, math.inf
    for rho, d in _dragged_kinds(scene, built):
        mass_over_6_pi_r = rho * sphere_volume_m3(d / 2.0) / (3.0 * math.pi * d)
        top = max(top, mass_over_6_pi_r / _shortest_tau_s(scene, built, rho, d))
        bottom = min(bottom, MIN_RESPONSE * mass_over_6_pi_r / interval_s)
    return DragResponse(*response_levels(top, bottom), built.coupling_interval_steps)


def interval_steps_for(scene, built, dt_s):
    """The coupling interval in DEM steps: ``coupling.interval_steps``, or when that is 0 the
    longest whole number of steps within the shortest tau_p, between 1 and
    MAX_AUTO_INTERVAL_STEPS (drag ``none`` has no tau_p: the porosity and buoyancy still
    follow the grains). The same with ``coupling.drag_response`` "per_step", which tau_p no
    longer bounds: a longer interval there is a setting to measure, not a default yet."""
    if scene.coupling.interval_steps:
        return scene.coupling.interval_steps
    steps = shortest_relaxation_time_s(scene, built) / dt_s
    return max(1, int(min(steps, MAX_AUTO_INTERVAL_STEPS)))


def fluid_spec_for(scene, built, dt_s):
    """The fluid as the solver runs it: ``scene.fluid``, with its longest step held to the
    whole DEM steps within the shortest tau_p when ``coupling.fluid_step_within_tau_p``: a
    longer exchange would otherwise lengthen the fluid's step with it, up to one Courant-bound
    step an exchange, and the water's side of the drag with it (studies/paper_twins/reference)."""
    spec = scene.fluid
    if not scene.coupling.fluid_step_within_tau_p:
        return spec
    steps = max(1, int(shortest_relaxation_time_s(scene, built) / dt_s))
    cap_s = min(spec.max_delta_t_s, steps * dt_s)
    print(f"[coupling] the solver's step held within tau_p: at most {cap_s:.3g} s ({steps} DEM steps)",
          flush=True)
    return dataclasses.replace(spec, max_delta_t_s=cap_s,
                               initial_delta_t_s=min(spec.initial_delta_t_s, cap_s))


def check_interval(scene, built, dt_s):
    """Refuse (ParameterError) a coupling interval (``built.coupling_interval_steps``) beyond
    the explicit drag's stability limit 2 tau_p (``shortest_relaxation_time_s``) unless
    ``coupling.force_interval`` (then warn); warn above tau_p, where the slip overshoots.
    With ``coupling.drag_response`` "per_step" neither applies (``sim.engines.drag_response``).
    Prints the interval, tau_p and their ratio; returns the warning message or None."""
    from coupling.drag import coupling_interval_ok
    steps = built.coupling_interval_steps
    interval_s = steps * dt_s
    tau = shortest_relaxation_time_s(scene, built)
    if scene.coupling.drag_response == "per_step":
        print(f"[coupling] every {steps} DEM steps = {interval_s:.3g} s; shortest particle relaxation "
              f"time {tau:.3g} s (ratio {interval_s / tau:.3g}): the drag's response to each body's "
              f"velocity is applied every step, which this ratio does not bound", flush=True)
        return None
    print(f"[coupling] every {steps} DEM steps = {interval_s:.3g} s; shortest particle "
          f"relaxation time {tau:.3g} s (ratio {interval_s / tau:.3g}, stable up to 2)", flush=True)
    if interval_s > 2.0 * tau:
        longest = int(2.0 * tau / dt_s)
        allowed = (f"allowed range is [1, {longest}] at dt = {dt_s:.3g} s" if longest >= 1 else
                   f"no interval is allowed at dt = {dt_s:.3g} s: shorten run.dt_s")
        eps_p = densest_cell_solid_fraction(scene, built)
        msg = (f"coupling.interval_steps={steps!r}: {interval_s:.3g} s is beyond the explicit "
               f"drag's stability limit 2 tau_p = {2.0 * tau:.3g} s (tau_p: the shortest particle "
               f"relaxation time, at eps_p = {eps_p:.3g} and slips up to debris."
               f"max_impact_speed_m_s={scene.debris.max_impact_speed_m_s!r}); {allowed}")
        if not scene.coupling.force_interval:
            raise ParameterError(msg + "; set coupling.force_interval to run anyway")
        warnings.warn(msg + " (forced)")
        return msg
    msg = coupling_interval_ok(interval_s, tau)
    if msg:
        warnings.warn(msg)
    return msg


def check_centre_porosity(scene, built, dt_s):
    """Warn when ``centre`` porosity would drive the water faster than the fastest grain the
    scene expects (debris.max_impact_speed_m_s): a grain whose centre crosses a cell face moves
    its whole volume V_p to the next cell within one exchange, and the water it displaces runs
    through the face at about V_p / (V_cell^(2/3) dt_c); dense moving debris makes the solver
    diverge where that exceeds the speeds the scene resolves. Returns the message or None."""
    if scene.coupling.porosity != "centre":
        return None
    cell_m3 = cell_volume_m3(scene)
    v_p_m3 = sphere_volume_m3(float(built.debris_radii_m.max()))
    interval_s = built.coupling_interval_steps * dt_s
    speed = v_p_m3 / (cell_m3 ** (2.0 / 3.0) * interval_s)
    limit = scene.debris.max_impact_speed_m_s
    if speed <= limit:
        return None
    msg = (f"coupling.porosity='centre': a grain of {v_p_m3:.3g} m^3 crossing a face of the "
           f"{cell_m3 ** (1.0 / 3.0):.3g} m cells within one exchange ({interval_s:.3g} s) displaces "
           f"water at about {speed:.3g} m/s, above debris.max_impact_speed_m_s={limit!r}: moving "
           f"dense debris makes the solver diverge this way; use 'caps', larger cells or a "
           f"longer coupling interval")
    warnings.warn(msg)
    return msg


class FluidCoupling:
    """Owns the solver process and the exchange; called by the ``fluid_coupling`` engine."""

    def __init__(self, scene, built, case_dir, restart_time_s=None):
        """``restart_time_s``: continue the case already in ``case_dir`` from its fields
        written at that time (a resumed run), instead of starting from t = 0."""
        from yade import O
        from coupling.mapping import BoxMesh
        from fluid.case import restart_case
        from fluid.client import FluidClient
        self.scene = scene
        self.built = built
        self.spec = built.fluid_spec
        self.settings = scene.coupling
        from fluid.case import write_channel_case
        # SPEC "Frame", water in the debris block; F3 a wall where the scene's walls close it
        self.case = write_channel_case(case_dir, scene.channel, self.spec, water_in_block=True,
                                       closed_end=scene.walls is not None and scene.walls.closed_end)
        if restart_time_s is not None:
            restart_case(case_dir, restart_time_s)
        self.mesh = BoxMesh.from_case(self.case)
        ids = [built.debris.ids] + ([built.placed.body_ids] if built.placed is not None else [])
        self.all_ids = np.sort(np.concatenate(ids))
        self.all_radii = np.array([O.bodies[int(i)].shape.radius for i in self.all_ids])
        self.all_masses = np.array([O.bodies[int(i)].state.mass for i in self.all_ids])
        self.client = FluidClient(self.case, step_timeout_s=self.settings.step_timeout_s,
                                  niceness=solver_niceness(threads()))
        self.client.start()
        self.mesh.verify_cells(self.client.centres, self.client.volumes)
        n = self.mesh.n_cells
        self.u_f = np.zeros((n, 3))
        self.alpha = np.asarray(self.case_alpha(), float)
        self.grad_p = np.zeros((n, 3))
        self.last = None          # the last ExchangeResult
        self.last_fluid = None    # the solver's last answer (fluid.client.FluidState; not checkpointed)
        self.fluid_eps_f = None   # the eps_f that goes with alpha: the one its step was solved to
        self._sent_eps_f = None
        self.last_ids = np.zeros(0, dtype=np.int64)
        self.error = None
        self.exchanges = 0
        self.initial_water_m3 = math.nan  # the block's pore water as the first exchange fills it
        # the DEM's wall time in the exchange, waiting for the solver; the solver's own
        self.wall = {"gather_s": 0.0, "exchange_s": 0.0, "fluid_wait_s": 0.0, "fluid_solver_s": 0.0}
        self.write_fields_at_iter = None    # the exchange that ends there writes the fluid's fields

    def state(self):
        """What the next exchange needs besides the solver's fields (written at the same time:
        the step under way is collected first); None between two exchanges, where the
        solver's fields are not saved."""
        from yade import O
        if O.iter % self.built.coupling_interval_steps:
            return None
        if self.error is None:
            self.collect()
        response = self.built.drag_response
        return {"u_f": self.u_f, "alpha": self.alpha, "grad_p": self.grad_p,
                "fluid_eps_f": self.fluid_eps_f, "exchanges": self.exchanges, "wall": dict(self.wall),
                "initial_water_m3": self.initial_water_m3,
                "drag_response": None if response is None else response.state()}

    def restore(self, state):
        self.u_f, self.alpha, self.grad_p = state["u_f"], state["alpha"], state["grad_p"]
        self.fluid_eps_f = state["fluid_eps_f"]
        self.exchanges, self.wall = state["exchanges"], dict(state["wall"])
        self.initial_water_m3 = state["initial_water_m3"]
        if self.built.drag_response is not None:
            self.built.drag_response.restore(state["drag_response"])

    def case_alpha(self):
        """The initial water fraction per cell, as the case writer set it."""
        from fluid.case import block_water_box
        from fluid.fractions import box_fraction
        return box_fraction(self.case.size_m, self.case.n_cells_xyz, block_water_box(self.scene.channel))

    def interval_s(self):
        from yade import O
        return self.built.coupling_interval_steps * O.dt

    def _alive(self):
        acc = self.built.debris
        alive_grains = acc.ids[acc.alive]
        if self.built.placed is None:
            return alive_grains
        return np.concatenate([alive_grains, self.built.placed.body_ids])

    def __call__(self):
        """One exchange. The solver's step from the last exchange to now ran beside the DEM
        steps since (its answer is needed only now); the step to the next exchange is handed
        to it here and runs beside the next DEM steps: the same sequence as waiting for it,
        the solver's time hidden behind the DEM's when a core is free."""
        from yade import O, Vector3
        import time
        from coupling.exchange import compute_exchange
        try:
            self.collect()
            t0 = time.perf_counter()
            ids = self._alive()
            table = self.built.debris.table
            pos, vel = table.positions_and_velocities(ids)
            bodies = O.bodies
            rows = np.searchsorted(self.all_ids, ids)
            radii = self.all_radii[rows]
            t1 = time.perf_counter()
            response = self.built.drag_response
            ex = compute_exchange(self.mesh, pos, vel, radii, self.u_f, self.alpha,
                                  gravity_m_s2=self.scene.gravity_m_s2, fluid=self.spec,
                                  grad_p_Pa_m=self.grad_p, drag=self.settings.drag,
                                  porosity=self.settings.porosity, buoyancy=self.settings.buoyancy,
                                  smoothing=self.settings.smoothing,
                                  smoothing_length_m=self.settings.smoothing_length_m,
                                  with_response=response is not None,
                                  extra_force_on_fluid_N=None if response is None else
                                  response.reaction_on_fluid_N(ids, pos, vel, O.dt))
            if self.exchanges == 0:     # the solver starts from these eps_f and the case's alpha
                self.initial_water_m3 = float(np.sum(self.alpha * ex.eps_f) * self.mesh.cell_volume_m3)
                self.fluid_eps_f = ex.eps_f
            write = self.write_fields_at_iter == O.iter + self.built.coupling_interval_steps
            self.client.send_step(O.time + self.interval_s(), ex.eps_f, ex.k_sl_kg_m3_s,
                                  ex.u_s_m_s, set_epsf=self.exchanges == 0, write=write)
            self._sent_eps_f = ex.eps_f     # the solver's eps_f where that step ends
            held = ex.drag_N + ex.buoyancy_N
            if response is not None:     # its engines take -b u every step: hold F + b u
                held = held + response.hold(ids, radii, self.all_masses[rows], vel, ex.response_kg_s,
                                            pos, O.dt)[:, None] * vel
            set_force = O.forces.setPermF       # bound once; a tuple converts faster than a Vector3 made in Python
            for i, f in zip(ids.tolist(), map(tuple, held.tolist())):
                set_force(i, f)
            if not np.array_equal(self.last_ids, ids):
                for i in np.setdiff1d(self.last_ids, ids):   # removed grains keep no force
                    if bodies[int(i)] is not None:
                        O.forces.setPermF(int(i), Vector3(0, 0, 0))
            self.last, self.last_ids = ex, ids
            self.exchanges += 1
            t2 = time.perf_counter()
            self.wall["gather_s"] += t1 - t0
            self.wall["exchange_s"] += t2 - t1
        except Exception as err:          # noqa: BLE001  (re-raised by sim.run.run)
            self.error = err
            O.pause()

    def collect(self):
        """Take the solver's answer to the step under way, if one is: the fields the next
        exchange uses (the solver then stands at the DEM's time, at an exchange)."""
        import time
        from yade import O
        from fluid.client import FluidSolverError
        if self.client.sent_at is None:
            return
        t0 = time.perf_counter()
        fluid = self.client.receive_step()
        if abs(fluid.time_s - O.time) > 1e-9 * max(O.time, 1.0):
            raise FluidSolverError(f"the solver answered for t = {fluid.time_s!r} s at the exchange "
                                   f"of t = {O.time!r} s")
        self.u_f, self.alpha, self.grad_p = fluid.U, fluid.alpha, fluid.gradp
        self.last_fluid = fluid
        self.fluid_eps_f = self._sent_eps_f
        self.wall["fluid_wait_s"] += time.perf_counter() - t0
        self.wall["fluid_solver_s"] += fluid.fluid_wall_s

    def fluid_forces_on_nodes_N(self, node_velocities_m_s=None):
        """(N_nodes, 3) drag + buoyancy on each barrier node: held from the last exchange;
        with the per-step drag response, less b (u - u_n) at the nodes' velocities now
        (``node_velocities_m_s``, in the order of ``placed.body_ids``)."""
        placed = self.built.placed
        out = np.zeros((len(placed.body_ids), 3))
        if self.last is None:
            return out
        is_node = np.isin(self.last_ids, placed.body_ids)
        rows = np.searchsorted(placed.body_ids, self.last_ids[is_node])
        out[rows] = (self.last.drag_N + self.last.buoyancy_N)[is_node]
        response = self.built.drag_response
        if response is not None and node_velocities_m_s is not None:
            _, _, u_n, b = response.last
            out[rows] -= b[is_node, None] * (node_velocities_m_s[rows] - u_n[is_node])
        return out

    def water_volumes_m3(self, barrier_x_m):
        """(upstream of x, downstream of x) water volume: sum alpha eps_f V over cells, with the
        solver's latest alpha and the eps_f it was solved with (the previous exchange's)."""
        if self.fluid_eps_f is None:
            return math.nan, math.nan
        water = self.alpha * self.fluid_eps_f * self.mesh.cell_volume_m3
        x = self.client.centres[:, 0]
        return float(water[x < barrier_x_m].sum()), float(water[x >= barrier_x_m].sum())

    def stop(self, write=False):
        """Stop the solver. ``write``: at an exchange (a checkpoint), take the answer to the
        step under way first and have the solver write its fields at this time; otherwise the
        step under way (it ends past the DEM's last step) is dropped with its answer."""
        if self.client is not None:
            if write and self.error is None:
                self.collect()
            self.client.stop(write=write)
