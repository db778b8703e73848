"""NetData: a barrier net as plain arrays, the hand-over format between builders and YADE.

Frame (SPEC "Frame"): x down-slope, y normal to the bed (bed at y = 0), z across the channel.
The net lies in the plane x = x0_m.

Conventions
- ``bond_component`` holds small ints indexing ``COMPONENTS`` = ("single_wire",
  "double_twist", "cable"); ``component_index(name)`` converts a name.
- Bonds are stored with i < j. Within one component no node pair appears twice. A cable
  bond may join the same pair as a net bond (SPEC: cables are extra bonds on top of the
  net's own); this happens only in the rectangular net, whose horizontal wires run along a
  level. YADE allows one interaction per body pair, so whoever builds the bonds in YADE must
  merge such pairs: ``coinciding_pairs()`` lists them. Hexagonal and diamond nets have no
  bond inside a level, hence never a coinciding pair.
- ``cable_id`` is -1 for net bonds, else the cable's 0-based index counted from the bottom;
  the paper numbers cables No. 1, 2, ... from the bottom: ``paper_cable_number``.
- ``row`` is the node's level (0 = lowest, y = y0_m + row * d1_m); ``col`` counts half
  horizontal spacings (z = z_first_m + col * d2_m / 2). ``edge_flags`` is a bit mask of
  ``EDGE_BITS``: a node is on the bottom/top edge if it is in the lowest/highest level, on
  the left/right edge if it is the first/last node of its level (smallest/largest z).
  Interior nodes have flags 0.
"""
from dataclasses import dataclass

import numpy as np

COMPONENTS = ("single_wire", "double_twist", "cable")
EDGES = ("bottom", "top", "left", "right")
EDGE_BITS = {"bottom": 1, "top": 2, "left": 4, "right": 8}
NO_CABLE = -1


def component_index(name):
    """Index of a component name in COMPONENTS."""
    return COMPONENTS.index(name)


def paper_cable_number(cable_id):
    """The paper's cable number (No. 1 = lowest) of a 0-based cable index."""
    return int(cable_id) + 1


def cable_id_of_paper_number(number):
    """The 0-based cable index of the paper's cable No. ``number``."""
    return int(number) - 1


def _frozen(array, dtype):
    a = np.array(array, dtype=dtype)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)  # arrays: compare fields explicitly, not with ==
class NetData:
    """A barrier net. Arrays are read-only; derive new nets with ``dataclasses.replace``.

    nodes (N, 3) node centres [m]; bonds (M, 2) node indices, i < j; bond_component (M,)
    indices into COMPONENTS; cable_id (M,) -1 or cable index; anchored (N,) nodes fixed in
    all 6 DOF; anchor_edges the edge names that were anchored; row, col, edge_flags (N,) as
    in the module docstring; width_m, height_m the span of the node centres along z and y
    (the realised size, may be smaller than the requested one); d1_m, d2_m the vertical and
    horizontal node spacing; x0_m the net's plane; pattern the lattice name;
    requested_width_m, requested_height_m the size the builder was asked for.
    """
    pattern: str
    nodes: np.ndarray
    bonds: np.ndarray
    bond_component: np.ndarray
    cable_id: np.ndarray
    anchored: np.ndarray
    anchor_edges: tuple
    row: np.ndarray
    col: np.ndarray
    edge_flags: np.ndarray
    width_m: float
    height_m: float
    d1_m: float
    d2_m: float
    x0_m: float
    node_radius_m: float
    requested_width_m: float
    requested_height_m: float

    def __post_init__(self):
        for name, dtype in (("nodes", float), ("bonds", np.int64), ("bond_component", np.int8),
                            ("cable_id", np.int64), ("anchored", bool), ("row", np.int64),
                            ("col", np.int64), ("edge_flags", np.uint8)):
            object.__setattr__(self, name, _frozen(getattr(self, name), dtype))
        n, m = len(self.nodes), len(self.bonds)
        if self.nodes.shape != (n, 3) or self.bonds.shape != (m, 2):
            raise ValueError("nodes must be (N, 3) and bonds (M, 2)")
        for name, length in (("bond_component", m), ("cable_id", m), ("anchored", n),
                             ("row", n), ("col", n), ("edge_flags", n)):
            if getattr(self, name).shape != (length,):
                raise ValueError(f"{name} must have shape ({length},)")
        object.__setattr__(self, "anchor_edges", tuple(self.anchor_edges))

    @property
    def node_count(self):
        return len(self.nodes)

    @property
    def cable_count(self):
        return int(self.cable_id.max()) + 1 if np.any(self.cable_id >= 0) else 0

    def bonds_of(self, component):
        """Boolean mask of the bonds of one component (name from COMPONENTS)."""
        return self.bond_component == component_index(component)

    def counts(self):
        """Bond count per component, node count, anchored node count and cable count."""
        out = {name: int(np.count_nonzero(self.bonds_of(name))) for name in COMPONENTS}
        out["bonds"] = len(self.bonds)
        out["nodes"] = self.node_count
        out["anchored"] = int(np.count_nonzero(self.anchored))
        out["cables"] = self.cable_count
        return out

    def edge_nodes(self, edge):
        """Indices of the nodes on one edge (name from EDGES)."""
        return np.flatnonzero(self.edge_flags & EDGE_BITS[edge])

    def bond_lengths_m(self):
        return np.linalg.norm(self.nodes[self.bonds[:, 1]] - self.nodes[self.bonds[:, 0]], axis=1)

    def bond_midpoints_m(self):
        return 0.5 * (self.nodes[self.bonds[:, 0]] + self.nodes[self.bonds[:, 1]])

    def coinciding_pairs(self):
        """(K, 2) node pairs joined by more than one bond (necessarily of different components)."""
        pairs, counts = np.unique(self.bonds, axis=0, return_counts=True)
        return pairs[counts > 1].reshape(-1, 2)
