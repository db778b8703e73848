"""Barrier types by name, and the count report against the paper's Table 3.

    build_barrier("III")                       # paper's Barrier III, 1.2 m x 1.06 m
    build_barrier("I", height_m=1.48)          # the uniform barrier of Groups I-II
    build_barrier("group_III", width_m=..., height_m=...)   # Fig. 10 net, 6 cables 1 m apart
    build_barrier("diamond", cable_count=2)
    barrier_net(scene.barrier)                 # the net a scene's Barrier description names

The types fill ``base.families.BARRIER_TYPES``.

Run ``/usr/bin/python3 -m barrier_builders.barrier_types`` for the count report.
"""
import inspect
import sys
from dataclasses import dataclass, field

from base.families import BARRIER_TYPES
from base.validate import ParameterError, check_int, positive

from .lattices import chain_net, diamond_net, hexagonal_net, rectangular_net
from .reinforce import evenly_spaced_elevations_m, with_cables

# Table 3 (H2 = 1.06 m) and its footnote on the cables
PAPER_COUNTS = {"I": {"single_wire": 2305, "double_twist": 0, "cables": 0},
                "II": {"single_wire": 1508, "double_twist": 797, "cables": 0},
                "III": {"single_wire": 1508, "double_twist": 797, "cables": 3}}
PAPER_CABLE_BONDS = 87
PAPER_CABLE_NODES = 88


@dataclass(frozen=True)
class BarrierType:
    """A named barrier: a net builder, arguments it always gets (``fixed``), defaults the
    caller may override, the cables added (count, spacing; None = count + 1 equal bands)
    and the arguments the caller must give."""
    description: str
    net_builder: object
    fixed: dict = field(default_factory=dict)
    defaults: dict = field(default_factory=dict)
    cable_count: int = 0
    cable_spacing_m: float = None
    required: tuple = ()

    def parameters(self):
        """The keyword arguments ``build_barrier`` accepts for this type."""
        net_params = [p for p in inspect.signature(self.net_builder).parameters if p not in self.fixed]
        return tuple(net_params) + CABLE_PARAMS

    def check_parameters(self, params):
        """Raise ParameterError unless ``params`` (a mapping) are all arguments of this type."""
        allowed = self.parameters()
        for key in params:
            if key not in allowed:
                raise ParameterError(f"{key}={params[key]!r}: not a parameter of barrier "
                                     f"{self.description!r}; valid choices are {sorted(allowed)}")


CABLE_PARAMS = ("cable_count", "cable_spacing_m", "cable_elevations_m")
_TYPES = {
    "I": BarrierType("paper's Barrier I: hexagonal net, all bonds single wires",
                     hexagonal_net, fixed={"double_twists": False}),
    "II": BarrierType("paper's Barrier II: hexagonal net, vertical twists as double twists",
                      hexagonal_net, fixed={"double_twists": True}),
    "III": BarrierType("paper's Barrier III: Barrier II + 3 equally spaced horizontal cables",
                       hexagonal_net, fixed={"double_twists": True}, cable_count=3),
    "hexagonal": BarrierType("hexagonal double-twist net", hexagonal_net),
    "rectangular": BarrierType("rectangular net, single wires", rectangular_net),
    "diamond": BarrierType("diamond net, single wires", diamond_net),
    "chain": BarrierType("straight chain of bonded nodes along z (bond and cantilever tests)",
                         chain_net),
    # Fig. 10: the net size is not in the paper's text, so the caller gives it
    "group_III": BarrierType("Group III (Fig. 10): hexagonal net, 6 cables 1 m apart centred "
                             "on mid-height, lateral edges fixed", hexagonal_net,
                             fixed={"double_twists": False},
                             defaults={"anchor_edges": ("left", "right")}, cable_count=6,
                             cable_spacing_m=1.0, required=("width_m", "height_m")),
}
for _name, _type in _TYPES.items():
    BARRIER_TYPES.register(_name, _type)


def build_barrier(name, **params):
    """NetData of the barrier type ``name`` (a key of BARRIER_TYPES), net arguments
    overriding the type's defaults. Cables: ``cable_count`` equally spaced (with an optional
    ``cable_spacing_m``), or explicit ``cable_elevations_m`` (replacing the type's own
    cables); ``cable_count=0`` for none."""
    bt = BARRIER_TYPES.get(name)
    bt.check_parameters(params)
    for key in bt.required:
        if key not in params:
            raise ParameterError(f"{key}: barrier {name!r} needs it (the paper does not give "
                                 "it); required: " + ", ".join(bt.required))
    elevations = params.pop("cable_elevations_m", None)
    if elevations is not None and params.get("cable_count"):
        raise ParameterError(f"cable_elevations_m={elevations!r}: give either it or "
                             f"cable_count={params['cable_count']!r}, not both")
    count = check_int("cable_count", params.pop("cable_count", bt.cable_count), lo=0)
    spacing = params.pop("cable_spacing_m", bt.cable_spacing_m)
    if spacing is not None:
        positive("cable_spacing_m", spacing)
    net = bt.net_builder(**{**bt.defaults, **params, **bt.fixed})
    if elevations is not None:
        return with_cables(net, elevations)
    if count:
        return with_cables(net, evenly_spaced_elevations_m(net, count, spacing))
    return net


def barrier_net(barrier):
    """The NetData of a scene's ``base.scene.Barrier``: its type and net parameters, with
    nodes of its node material's radius unless the parameters say otherwise."""
    params = dict(barrier.net_params)
    params.setdefault("node_radius_m", barrier.node.radius_m)
    return build_barrier(barrier.barrier_type, **params)


def report_counts(file=sys.stdout):
    """Print this project's bond counts for Barriers I-III (1.2 m x 1.06 m, d1 = 0.02 m,
    d2 = 0.04 m) beside Table 3's; return {barrier: (ours, paper)}."""
    table = {}
    print("barrier  component      project  paper", file=file)
    for name, paper in PAPER_COUNTS.items():
        ours = build_barrier(name).counts()
        table[name] = (ours, paper)
        for key in ("single_wire", "double_twist", "cables"):
            print(f"{name:8s} {key:13s} {ours[key]:8d} {paper[key]:6d}", file=file)
    net = build_barrier("III")
    for cable in range(net.cable_count):
        bonds = net.bonds[net.cable_id == cable]
        print(f"III      cable No. {cable + 1}: {len(bonds)} bonds joining "
              f"{len(set(bonds.ravel()))} nodes at y = {net.nodes[bonds[0, 0], 1]:.3f} m "
              f"(paper: {PAPER_CABLE_BONDS} bonds joining {PAPER_CABLE_NODES} nodes)", file=file)
    print(f"realised net: {net.width_m:.3f} m x {net.height_m:.3f} m of node centres "
          f"(requested {net.requested_width_m:g} m x {net.requested_height_m:g} m), "
          f"{net.node_count} nodes", file=file)
    return table


if __name__ == "__main__":
    report_counts()
