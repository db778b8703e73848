"""Net builders: hexagonal double-twist, rectangular and diamond lattices of nodes and bonds.

All three use the same spacing parameters: nodes sit on levels d1_m apart in y, and within a
level d2_m apart in z. Levels alternate between "full" levels of n = floor(width / d2) nodes
and, where the pattern staggers them, "offset" levels of n - 1 nodes shifted by d2 / 2. The
full levels are centred across the channel [0, width_m], so the outer nodes sit d2 / 2 or
more from the side walls; the lowest level is at y0_m (default: one node radius, the nodes
resting on the bed). The realised size (span of the node centres) is reported in
NetData.width_m / height_m: for 1.2 m x 1.06 m with d2 = 0.04 m it is 1.16 m x 1.06 m.

Hexagonal double-twist net (paper Section 2.2, Fig. 2, Fig. 17, Table 3)
    A double-twist mesh has hexagons with vertical sides: each vertical side is a twist of
    two wires, each slanted side a single wire. Nodes sit at both ends of every twist. So
    levels come in pairs (2k, 2k + 1) joined by vertical "twist" bonds of length d1; the top
    level of pair k joins the bottom level of pair k + 1 by slanted bonds to the two nodes
    d2 / 2 to either side (length sqrt(d1^2 + d2^2 / 4)). Pairs alternate full and offset,
    which makes the hexagons (width d2, height 4 d1). The level count is rounded down to an
    even number so the net ends with whole twists.

    Counts at 1.2 m x 1.06 m, d1 = 0.02 m, d2 = 0.04 m: 54 levels = 27 twist layers, 14 of
    30 twists and 13 of 29, i.e. 797 twist bonds; 26 gaps of 2 x 29 = 58 slanted bonds, i.e.
    1,508. Total 2,305. These are exactly Table 3: Barrier I has all 2,305 as single wires;
    Barrier II makes the 797 vertical twist bonds double twists (Fig. 17B, green vertical
    bonds) and keeps 1,508 single wires. So the paper's Table 3 fixes the lattice: the
    twists are the vertical bonds and the net holds 30 nodes per full level. The only count
    that does not fit is the cable footnote ("87 bonds connecting 88 particles"): a level of
    this net holds 30 (or 29) nodes, so a cable along one level has 29 (or 28) bonds; 88
    nodes at one elevation across 1.2 m would need a spacing of 1.2 / 87 = 0.0138 m < d2.
    (88 is the node count of three consecutive levels, 29 + 29 + 30, which may be how the
    paper's cable was counted; this project keeps one level per cable, as the text says:
    "connecting the physical nodes of the same elevation".)

Rectangular net: every level full; horizontal bonds (d2) within a level and vertical
bonds (d1) between levels. Diamond net: levels alternate full and offset; every node joins
the nodes d2 / 2 to either side on the levels above and below (rhombic openings of width d2
and height 2 d1). All their bonds are single wires.
"""
import numpy as np

from base.validate import ParameterError, check_choice, check_range, positive

from .net import EDGE_BITS, NO_CABLE, NetData, component_index
from .reinforce import check_anchor_edges, with_anchors

DEFAULT_WIDTH_M = 1.2          # W1, Table 1
DEFAULT_HEIGHT_M = 1.06        # H2, Section 4 (1.48 m in Groups I-II)
DEFAULT_D1_M = 0.02
DEFAULT_D2_M = 0.04
DEFAULT_NODE_RADIUS_M = 0.005  # node diameter 0.01 m
DEFAULT_X0_M = 6.0             # L2, Table 1
DEFAULT_ANCHOR_EDGES = ("bottom", "left", "right")  # SPEC "Barriers"
_EPS = 1e-9                    # relative slack for floor() of size / spacing


def hexagonal_net(width_m=DEFAULT_WIDTH_M, height_m=DEFAULT_HEIGHT_M, d1_m=DEFAULT_D1_M,
                  d2_m=DEFAULT_D2_M, node_radius_m=DEFAULT_NODE_RADIUS_M, x0_m=DEFAULT_X0_M,
                  y0_m=None, double_twists=False, anchor_edges=DEFAULT_ANCHOR_EDGES):
    """Hexagonal double-twist net; twist bonds are "double_twist" if ``double_twists``,
    else "single_wire" (Barrier I). See the module docstring for the lattice."""
    size = _check_common(width_m, height_m, d1_m, d2_m, node_radius_m, x0_m, y0_m,
                         anchor_edges, min_levels=4)
    check_choice("double_twists", double_twists, (False, True))
    n_levels = size["n_levels"] - size["n_levels"] % 2
    offset_of_level = (np.arange(n_levels) // 2) % 2
    grid = _node_grid(offset_of_level, size["n_full"])
    twist = "double_twist" if double_twists else "single_wire"
    rules = [(1, 0, lambda r: r % 2 == 0, twist),
             (1, 1, lambda r: r % 2 == 1, "single_wire"),
             (1, -1, lambda r: r % 2 == 1, "single_wire")]
    return _assemble("hexagonal", grid, rules, size, width_m, height_m, d1_m, d2_m,
                     node_radius_m, x0_m, anchor_edges)


def rectangular_net(width_m=DEFAULT_WIDTH_M, height_m=DEFAULT_HEIGHT_M, d1_m=DEFAULT_D1_M,
                    d2_m=DEFAULT_D2_M, node_radius_m=DEFAULT_NODE_RADIUS_M, x0_m=DEFAULT_X0_M,
                    y0_m=None, anchor_edges=DEFAULT_ANCHOR_EDGES):
    """Rectangular net: square-ish openings d2 wide and d1 high, all single wires."""
    size = _check_common(width_m, height_m, d1_m, d2_m, node_radius_m, x0_m, y0_m,
                         anchor_edges, min_levels=2)
    grid = _node_grid(np.zeros(size["n_levels"], dtype=int), size["n_full"])
    rules = [(0, 2, _every_row, "single_wire"), (1, 0, _every_row, "single_wire")]
    return _assemble("rectangular", grid, rules, size, width_m, height_m, d1_m, d2_m,
                     node_radius_m, x0_m, anchor_edges)


def diamond_net(width_m=DEFAULT_WIDTH_M, height_m=DEFAULT_HEIGHT_M, d1_m=DEFAULT_D1_M,
                d2_m=DEFAULT_D2_M, node_radius_m=DEFAULT_NODE_RADIUS_M, x0_m=DEFAULT_X0_M,
                y0_m=None, anchor_edges=DEFAULT_ANCHOR_EDGES):
    """Diamond net: rhombic openings d2 wide and 2 d1 high, all single wires."""
    size = _check_common(width_m, height_m, d1_m, d2_m, node_radius_m, x0_m, y0_m,
                         anchor_edges, min_levels=2)
    grid = _node_grid(np.arange(size["n_levels"]) % 2, size["n_full"])
    rules = [(1, 1, _every_row, "single_wire"), (1, -1, _every_row, "single_wire")]
    return _assemble("diamond", grid, rules, size, width_m, height_m, d1_m, d2_m,
                     node_radius_m, x0_m, anchor_edges)


def chain_net(node_count=2, spacing_m=DEFAULT_D1_M, node_radius_m=DEFAULT_NODE_RADIUS_M,
              x0_m=0.0, y0_m=None, anchor_edges=("left",)):
    """A straight chain of ``node_count`` nodes along z, ``spacing_m`` apart, bonded in
    sequence by single wires: the one-bond and cantilever tests' specimen. Its "left" edge is
    the first node, "right" the last; it is one level, so "bottom" and "top" are all nodes."""
    from base.validate import check_int
    check_int("node_count", node_count, lo=2)
    positive("node_radius_m", node_radius_m)
    _check_with_reason("spacing_m", spacing_m, 2.0 * node_radius_m, "more than a node's "
                       "diameter 2 * node_radius_m, or neighbouring nodes would touch")
    check_range("x0_m", x0_m)
    y0 = node_radius_m if y0_m is None else y0_m
    check_anchor_edges(anchor_edges)
    size = {"n_full": node_count, "n_levels": 1, "z_first_m": 0.0, "y0_m": float(y0)}
    grid = _node_grid(np.zeros(1, dtype=np.int64), node_count)
    length = (node_count - 1) * spacing_m
    return _assemble("chain", grid, [(0, 2, _every_row, "single_wire")], size, length, 0.0,
                     spacing_m, spacing_m, node_radius_m, x0_m, anchor_edges)

def _every_row(rows):
    return np.ones_like(rows, dtype=bool)


def _check_common(width_m, height_m, d1_m, d2_m, node_radius_m, x0_m, y0_m, anchor_edges,
                  min_levels):
    """Check every size argument; return level and node counts and the lattice origin."""
    positive("node_radius_m", node_radius_m)
    diameter = 2.0 * node_radius_m
    for name, spacing in (("d1_m", d1_m), ("d2_m", d2_m)):
        _check_with_reason(name, spacing, diameter, "more than a node's diameter "
                           "2 * node_radius_m, or neighbouring nodes would touch")
    _check_with_reason("width_m", width_m, 2.0 * d2_m, "at least two nodes per level, "
                       "i.e. 2 * d2_m", lo_open=False)
    _check_with_reason("height_m", height_m, (min_levels - 1) * d1_m,
                       f"at least {min_levels} node levels, i.e. {min_levels - 1} * d1_m",
                       lo_open=False)
    check_range("x0_m", x0_m)
    y0 = node_radius_m if y0_m is None else y0_m
    _check_with_reason("y0_m", y0, node_radius_m, "nodes above the bed: y0_m >= node_radius_m",
                       lo_open=False)
    check_anchor_edges(anchor_edges)
    n_full = int(np.floor(width_m / d2_m + _EPS))
    return {"n_full": n_full,
            "n_levels": int(np.floor(height_m / d1_m + _EPS)) + 1,
            "z_first_m": 0.5 * (width_m - (n_full - 1) * d2_m),
            "y0_m": float(y0)}


def _check_with_reason(name, value, lo, reason, lo_open=True):
    try:
        check_range(name, value, lo=lo, lo_open=lo_open)
    except ParameterError as err:
        raise ParameterError(f"{err}: needs {reason}") from None


def _node_grid(offset_of_level, n_full):
    """(levels, 2 n_full - 1) array of node indices by (row, half-column), -1 where none.

    A full level (offset 0) holds even half-columns 0, 2, ..., 2 (n_full - 1); an offset
    level (offset 1) the odd ones 1, 3, ..., 2 n_full - 3."""
    n_cols = 2 * n_full - 1
    cols = np.arange(n_cols)
    present = (cols[None, :] % 2) == np.asarray(offset_of_level)[:, None]
    grid = np.full(present.shape, -1, dtype=np.int64)
    grid[present] = np.arange(np.count_nonzero(present))
    return grid


def _assemble(pattern, grid, rules, size, width_m, height_m, d1_m, d2_m, node_radius_m, x0_m,
              anchor_edges):
    """NetData from a node grid and bond rules (d_row, d_half_col, which rows, component)."""
    rows, cols = np.nonzero(grid >= 0)  # row-major: same order as the indices in grid
    nodes = np.column_stack([np.full(len(rows), float(x0_m)),
                             size["y0_m"] + rows * d1_m,
                             size["z_first_m"] + cols * 0.5 * d2_m])
    bonds, component = [], []
    n_rows, n_cols = grid.shape
    for d_row, d_col, row_ok, name in rules:
        r, c = np.meshgrid(np.arange(n_rows), np.arange(n_cols), indexing="ij")
        r2, c2 = r + d_row, c + d_col
        inside = (r2 < n_rows) & (c2 >= 0) & (c2 < n_cols)
        r, c, r2, c2 = r[inside], c[inside], r2[inside], c2[inside]
        a, b = grid[r, c], grid[r2, c2]
        keep = (a >= 0) & (b >= 0) & row_ok(r)
        bonds.append(np.sort(np.column_stack([a[keep], b[keep]]), axis=1))
        component.append(np.full(np.count_nonzero(keep), component_index(name)))
    bonds = np.concatenate(bonds)
    edge_flags = np.zeros(len(rows), dtype=np.uint8)
    edge_flags[rows == 0] |= EDGE_BITS["bottom"]
    edge_flags[rows == n_rows - 1] |= EDGE_BITS["top"]
    for r in range(n_rows):
        in_row = np.flatnonzero(rows == r)
        edge_flags[in_row[np.argmin(cols[in_row])]] |= EDGE_BITS["left"]
        edge_flags[in_row[np.argmax(cols[in_row])]] |= EDGE_BITS["right"]
    net = NetData(pattern=pattern, nodes=nodes, bonds=bonds,
                  bond_component=np.concatenate(component),
                  cable_id=np.full(len(bonds), NO_CABLE), anchored=np.zeros(len(rows), bool),
                  anchor_edges=(), row=rows, col=cols, edge_flags=edge_flags,
                  width_m=float(np.ptp(nodes[:, 2])), height_m=float(np.ptp(nodes[:, 1])),
                  d1_m=float(d1_m), d2_m=float(d2_m), x0_m=float(x0_m),
                  node_radius_m=float(node_radius_m), requested_width_m=float(width_m),
                  requested_height_m=float(height_m))
    return with_anchors(net, anchor_edges)
