"""A scene is data: a frozen description from which ``sim.build`` assembles the engines.

Components a scene does not name are ``None`` (or empty) and add no engine: a static cable
test has no debris and no fluid; an unbreakable net gets no breakage check. Every field has a
unit-bearing name, a default and a check in ``__post_init__``.
"""
import dataclasses
import json
import math
from dataclasses import dataclass

from .constants import STANDARD_GRAVITY_M_S2
from .debris import Debris
from .families import (BARRIER_TYPES, BOND_LAWS, BUOYANCY_MODELS, DEFAULT_BUOYANCY, DEFAULT_DRAG,
                       DEFAULT_DRAG_RESPONSE, DEFAULT_POROSITY, DEFAULT_SMOOTHING, DRAG_LAWS,
                       DRAG_RESPONSES, POROSITY_METHODS, SMOOTHING_MODELS)
from .fluid import FluidSpec
from .geometry import Channel
from .materials import WALL, BondProperties, ContactMaterial, NodeMaterial
from .validate import ParameterError, check_choice, check_int, check_range, non_negative, positive


@dataclass(frozen=True)
class Barrier:
    """A net by registry name (``BARRIER_TYPES``, filled by ``barrier_builders.barrier_types``)
    and its bond properties.

    ``net_params`` are the builder's keyword arguments as (name, value) pairs. Components:
    single wire (Table 3: 2e8, 1e8 Pa), double twist and cable default to 2x and 4x the
    single wire. ``breakage_max_interval_steps`` bounds each bond's check interval,
    ``breakage_sweep_interval_steps`` how long a break YADE made itself goes unseen
    (``sim.engines.breakage``).
    ``settle_unbalanced_ratio`` > 0: before the run the net alone settles under gravity to that
    unbalanced-force ratio (``sim.build.settle_barrier``, at most ``settle_max_steps``
    relaxation steps) and the run starts at t = 0 from the net at rest; 0: the net starts
    unstressed at its installed geometry. ``node_inertia_scale`` multiplies the nodes'
    rotational inertia (a numerical choice: their spin against the bonds' bending and shear is
    the net's fastest mode; the wire's mass, weight and momentum are kept)."""
    barrier_type: str = "I"
    net_params: tuple = ()
    single_wire: BondProperties = BondProperties()
    double_twist: BondProperties = None
    cable: BondProperties = None
    bond_law: str = "parallel_bond"
    node: NodeMaterial = NodeMaterial()
    breakage_max_interval_steps: int = 1000
    breakage_sweep_interval_steps: int = 100
    breakage_margin: float = 0.5
    wire_strain_stress: tuple = ()
    wire_diameter_m: float = 0.0
    settle_unbalanced_ratio: float = 0.0
    settle_max_steps: int = 200_000
    node_inertia_scale: float = 1.0

    def __post_init__(self):
        check_choice("barrier_type", self.barrier_type, BARRIER_TYPES.names())
        BARRIER_TYPES.get(self.barrier_type).check_parameters(dict(self.net_params))
        if self.double_twist is None:
            object.__setattr__(self, "double_twist", self.single_wire.scaled(2.0))
        if self.cable is None:
            object.__setattr__(self, "cable", self.single_wire.scaled(4.0))
        check_choice("bond_law", self.bond_law, BOND_LAWS)
        check_int("breakage_max_interval_steps", self.breakage_max_interval_steps, lo=1)
        check_int("breakage_sweep_interval_steps", self.breakage_sweep_interval_steps, lo=1)
        check_range("breakage_margin", self.breakage_margin, 0.0, 1.0, lo_open=True)
        check_range("barrier.settle_unbalanced_ratio", self.settle_unbalanced_ratio, 0.0, 1.0,
                    hi_open=True)
        check_int("barrier.settle_max_steps", self.settle_max_steps, lo=1)
        check_range("barrier.node_inertia_scale", self.node_inertia_scale, 1.0, None)

    @property
    def props_by_component(self):
        return {"single_wire": self.single_wire, "double_twist": self.double_twist,
                "cable": self.cable}


@dataclass(frozen=True)
class PointLoad:
    """A force held constant on the node nearest to each of ``points_m``."""
    points_m: tuple
    force_N: tuple

    def __post_init__(self):
        if not self.points_m:
            raise ParameterError("point_load.points_m: needs at least one point")
        for p in self.points_m:
            if len(p) != 3:
                raise ParameterError(f"point_load.points_m: {p!r} is not an (x, y, z) point")
        if len(self.force_N) != 3 or not all(math.isfinite(f) for f in self.force_N):
            raise ParameterError(f"point_load.force_N={self.force_N!r}: must be a finite (Fx, Fy, Fz)")


WALL_FACES = ("bed", "left", "side_near", "side_far", "end")
CHANNEL_FACES = WALL_FACES[:4]        # F3 open: the paper's flume
TANK_FACES = WALL_FACES               # F3 closed too: a closed flume or a tank


@dataclass(frozen=True)
class Walls:
    """The channel's rigid frictional walls (SPEC "Frame": F1 bed, F2 left, F5/F6 sides; "end"
    closes F3, x = length_m, for the grains and, in a coupled scene, the fluid: a tank)."""
    faces: tuple = CHANNEL_FACES
    material: ContactMaterial = WALL

    @property
    def closed_end(self):
        return "end" in self.faces

    def __post_init__(self):
        for face in self.faces:
            check_choice("walls.faces", face, WALL_FACES)


@dataclass(frozen=True)
class Outputs:
    """Where results go and how often. ``h5_path`` empty: no file (interactive use)."""
    h5_path: str = ""
    report_interval_s: float = 1e-3
    snapshot_interval_s: float = 0.0     # 0: snapshots only at the end
    progress_interval_wall_s: float = 10.0
    flush_interval_wall_s: float = 30.0

    def __post_init__(self):
        positive("outputs.report_interval_s", self.report_interval_s)
        non_negative("outputs.snapshot_interval_s", self.snapshot_interval_s)
        positive("outputs.progress_interval_wall_s", self.progress_interval_wall_s)
        positive("outputs.flush_interval_wall_s", self.flush_interval_wall_s)


RELAXATION = ("none", "mass_scaled")


@dataclass(frozen=True)
class RunControl:
    """Time stepping and stopping. ``dt_s`` = 0 picks the step from the stiffest thing in the
    scene times ``dt_safety``; a given ``dt_s`` above that limit is refused unless
    ``force_dt``. A static run (dynamic relaxation) ends once, at two consecutive checks, the
    kinetic energy is below ``static_kinetic_energy_J`` and YADE's unbalanced-force ratio
    below ``static_unbalanced_ratio`` (each criterion used where > 0). ``relaxation`` =
    "mass_scaled" is dynamic relaxation: every free node gets the mass and inertia of its own
    stiffness (Jacobi scaling, so one step suits all of them; the static answer does not
    depend on masses, and gravity keeps the true weights as permanent forces) and kinetic
    damping stops all motion at each kinetic-energy peak. ``local_damping`` is YADE's
    NewtonIntegrator damping. ``checkpoint_interval_s`` > 0 saves the run (``sim.checkpoint``)
    that often, next to its HDF5 file. ``watchdog_interval_steps`` (0: off) is how often
    ``sim.watchdog`` looks for non-finite values, runaway energy and escaped grains."""
    end_time_s: float = 1.0
    dt_s: float = 0.0
    dt_safety: float = 0.5
    force_dt: bool = False
    local_damping: float = 0.0
    static_kinetic_energy_J: float = 0.0
    static_unbalanced_ratio: float = 0.0
    static_check_interval_steps: int = 200
    relaxation: str = "none"
    checkpoint_interval_s: float = 0.0
    watchdog_interval_steps: int = 1000

    def __post_init__(self):
        positive("run.end_time_s", self.end_time_s)
        non_negative("run.dt_s", self.dt_s)
        check_range("run.dt_safety", self.dt_safety, 0.0, 1.0, lo_open=True)
        check_range("run.local_damping", self.local_damping, 0.0, 1.0, hi_open=True)
        non_negative("run.static_kinetic_energy_J", self.static_kinetic_energy_J)
        non_negative("run.static_unbalanced_ratio", self.static_unbalanced_ratio)
        check_int("run.static_check_interval_steps", self.static_check_interval_steps, lo=1)
        check_choice("run.relaxation", self.relaxation, RELAXATION)
        non_negative("run.checkpoint_interval_s", self.checkpoint_interval_s)
        check_int("run.watchdog_interval_steps", self.watchdog_interval_steps, lo=0)

    @property
    def static(self):
        return self.static_kinetic_energy_J > 0 or self.static_unbalanced_ratio > 0


@dataclass(frozen=True)
class Coupling:
    """How grains and fluid exchange: every ``interval_steps`` DEM steps (0: the longest whole
    number of steps within the shortest particle relaxation time, ``interval_steps_for``), with
    the drag law, porosity method, buoyancy model and smoothing model named
    (``base.families``; a smoothing other than "none" over ``smoothing_length_m``). The fluid's
    domain is the channel's box with the scene's walls (F3 open unless ``Walls`` closes it).
    An interval beyond the explicit drag's stability limit is refused unless
    ``force_interval`` (``check_interval``). ``drag_response``: "held" holds each body's drag
    from the exchange over the interval; "per_step" lets YADE apply the drag's response to the
    body's velocity at every step (``sim.engines.coupling``), which the interval's limit then
    no longer bounds. ``fluid_step_within_tau_p``: the solver's step no longer than the whole
    DEM steps within the shortest tau_p (the automatic interval's length) whatever the
    interval, so that a longer exchange leaves the fluid's step as the automatic interval has
    it (``sim.engines.coupling.fluid_spec_for``)."""
    interval_steps: int = 0
    drag: str = DEFAULT_DRAG
    drag_response: str = DEFAULT_DRAG_RESPONSE
    porosity: str = DEFAULT_POROSITY
    buoyancy: str = DEFAULT_BUOYANCY
    smoothing: str = DEFAULT_SMOOTHING
    smoothing_length_m: float = 0.0
    step_timeout_s: float = 60.0
    force_interval: bool = False
    fluid_step_within_tau_p: bool = False

    def __post_init__(self):
        check_int("coupling.interval_steps", self.interval_steps, lo=0)
        check_choice("coupling.drag", self.drag, DRAG_LAWS.names())
        check_choice("coupling.drag_response", self.drag_response, DRAG_RESPONSES)
        check_choice("coupling.porosity", self.porosity, POROSITY_METHODS.names())
        check_choice("coupling.buoyancy", self.buoyancy, BUOYANCY_MODELS.names())
        check_choice("coupling.smoothing", self.smoothing, SMOOTHING_MODELS.names())
        non_negative("coupling.smoothing_length_m", self.smoothing_length_m)
        if (self.smoothing == "none") != (self.smoothing_length_m == 0):
            raise ParameterError(f"coupling.smoothing={self.smoothing!r} with smoothing_length_m="
                                 f"{self.smoothing_length_m!r}: a smoothing model needs a length > 0, "
                                 f"and 'none' takes none (0)")


@dataclass(frozen=True)
class Scene:
    """What is simulated. ``None`` components are absent and cost nothing."""
    name: str = "scene"
    gravity_m_s2: tuple = (0.0, -STANDARD_GRAVITY_M_S2, 0.0)
    channel: Channel = None
    barrier: Barrier = None
    point_loads: tuple = ()
    debris: Debris = None
    walls: Walls = None
    fluid: FluidSpec = None       # water and air, CFD mesh
    coupling: Coupling = None     # how grains and fluid exchange
    outputs: Outputs = Outputs()
    run: RunControl = RunControl()

    def __post_init__(self):
        if len(self.gravity_m_s2) != 3:
            raise ParameterError(f"gravity_m_s2={self.gravity_m_s2!r}: must be (gx, gy, gz)")
        if self.channel is not None and tuple(self.gravity_m_s2) != self.channel.gravity_m_s2():
            raise ParameterError("gravity_m_s2 must be channel.gravity_m_s2() in a channel scene; "
                                 "build the scene with Scene.in_channel")
        if self.point_loads and self.barrier is None:
            raise ParameterError("point_loads need a barrier to act on")
        if (self.barrier is not None and self.barrier.settle_unbalanced_ratio > 0
                and self.run.relaxation != "none"):
            raise ParameterError(f"barrier.settle_unbalanced_ratio={self.barrier.settle_unbalanced_ratio!r}"
                                 f" with run.relaxation={self.run.relaxation!r}: a relaxation run "
                                 "settles the net itself; settle only before a dynamic run (0)")
        if self.walls is not None and self.channel is None:
            raise ParameterError("walls need a channel (they are its faces)")
        ch = self.channel
        if self.barrier is not None and ch is not None and not ch.block_length_m < ch.barrier_x_m < ch.length_m:
            raise ParameterError(f"channel.barrier_x_m={ch.barrier_x_m!r}: a barrier stands between the block "
                                 f"and F3, allowed range is ({ch.block_length_m:g}, {ch.length_m:g})")
        if (self.fluid is None) != (self.coupling is None):
            raise ParameterError("fluid and coupling come together: give both or neither")
        if self.fluid is not None and (self.channel is None or self.debris is None):
            raise ParameterError("fluid needs a channel (its mesh) and debris (what it couples to)")

    @classmethod
    def in_channel(cls, channel, **kw):
        """A scene whose gravity is the channel's tilted gravity (one source for g)."""
        return cls(channel=channel, gravity_m_s2=channel.gravity_m_s2(), **kw)

    def to_json(self):
        """The whole description, for the HDF5 file's attributes."""
        def default(o):
            if dataclasses.is_dataclass(o):
                return {"type": type(o).__name__, **dataclasses.asdict(o)}
            return str(o)
        return json.dumps(dataclasses.asdict(self), default=default, sort_keys=True)


__all__ = ["Barrier", "Coupling", "Outputs", "PointLoad", "RunControl", "Scene", "Walls"]
