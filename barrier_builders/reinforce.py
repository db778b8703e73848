"""Compose nets: fix edges (anchors) and add cables, each returning a new NetData."""
import dataclasses

import numpy as np

from base.validate import ParameterError, check_int, check_range, positive

from .net import EDGE_BITS, EDGES, NO_CABLE, component_index


def check_anchor_edges(edges):
    """The edge names as a tuple in EDGES order; each must be one of EDGES."""
    if isinstance(edges, str):
        raise ParameterError(f"anchor_edges={edges!r}: must be a collection of edge names "
                             f"from {list(EDGES)}, e.g. ('bottom', 'left', 'right')")
    try:
        names = list(edges)
    except TypeError:
        raise ParameterError(f"anchor_edges={edges!r}: must be a collection of edge names "
                             f"from {list(EDGES)}") from None
    for name in names:
        if name not in EDGES:
            raise ParameterError(f"anchor_edges={edges!r}: {name!r} is not an edge; valid "
                                 f"choices are {list(EDGES)}")
    return tuple(e for e in EDGES if e in names)


def with_anchors(net, edges):
    """A copy of ``net`` whose anchored nodes are exactly the nodes on ``edges``."""
    edges = check_anchor_edges(edges)
    mask = sum(EDGE_BITS[e] for e in edges)
    return dataclasses.replace(net, anchored=(net.edge_flags & mask) != 0, anchor_edges=edges)


def nearest_level(net, elevation_m):
    """Row index of the level whose y is nearest ``elevation_m`` (ties go to the lower level)."""
    y0 = net.nodes[:, 1].min()
    return int(np.floor((elevation_m - y0) / net.d1_m + 0.5 - 1e-9))


def with_cables(net, elevations_m):
    """A copy of ``net`` with one cable per elevation [m, same frame as the nodes' y].

    A cable joins the nodes of the level nearest its elevation, in order of z, from one
    lateral edge to the other; its bonds are of component "cable", on top of the net's own
    bonds. Cables (old and new) are renumbered from the bottom. An elevation outside the net
    (below its lowest or above its highest node row) or two cables on one level fail."""
    elevations = _check_elevations(net, elevations_m)
    levels = [nearest_level(net, e) for e in elevations]
    old_levels = [int(net.row[net.bonds[net.cable_id == c, 0][0]]) for c in range(net.cable_count)]
    all_levels = old_levels + levels
    for level in set(all_levels):
        if all_levels.count(level) > 1:
            raise ParameterError(f"cable_elevations_m={list(elevations_m)!r}: two cables on the "
                                 f"node level at y = {_level_y(net, level):.4g} m "
                                 f"(levels are d1_m = {net.d1_m:g} m apart)")
    new_bonds = []
    for level in levels:
        nodes = np.flatnonzero(net.row == level)
        nodes = nodes[np.argsort(net.col[nodes])]
        new_bonds.append(np.column_stack([nodes[:-1], nodes[1:]]))
    new_bonds = np.sort(np.concatenate(new_bonds), axis=1)
    bonds = np.concatenate([net.bonds, new_bonds])
    component = np.concatenate([net.bond_component,
                                np.full(len(new_bonds), component_index("cable"))])
    # number every cable by the rank of its level, from the bottom
    rank = {level: k for k, level in enumerate(sorted(all_levels))}
    cable_bond = component == component_index("cable")
    cable_id = np.full(len(bonds), NO_CABLE)
    cable_id[cable_bond] = [rank[int(net.row[i])] for i in bonds[cable_bond, 0]]
    return dataclasses.replace(net, bonds=bonds, bond_component=component, cable_id=cable_id)


def evenly_spaced_elevations_m(net, count, spacing_m=None):
    """Elevations of ``count`` cables with equal vertical spacing on ``net``.

    Without ``spacing_m`` the cables split the net's height into count + 1 equal bands
    (Barrier III: 3 cables at 1/4, 1/2, 3/4 of the height). With ``spacing_m`` they are
    ``spacing_m`` apart and centred on the net's mid-height (Group III: 6 cables 1 m apart);
    the set must fit between the lowest and highest node rows."""
    count = check_int("cable_count", count, lo=1)
    y_low = float(net.nodes[:, 1].min())
    if spacing_m is None:
        return [y_low + k * net.height_m / (count + 1) for k in range(1, count + 1)]
    positive("cable_spacing_m", spacing_m)
    span = (count - 1) * spacing_m
    if span > net.height_m + 1e-9:
        raise ParameterError(f"cable_spacing_m={spacing_m!r}: {count} cables span {span:g} m, "
                             f"more than the net's height {net.height_m:g} m; allowed range is "
                             f"(0, {net.height_m / max(count - 1, 1):g}]")
    y_mid = y_low + 0.5 * net.height_m
    return [y_mid + (k - 0.5 * (count - 1)) * spacing_m for k in range(count)]


def _level_y(net, level):
    return float(net.nodes[:, 1].min()) + level * net.d1_m


def _check_elevations(net, elevations_m):
    try:
        elevations = [e for e in elevations_m]
    except TypeError:
        raise ParameterError(f"cable_elevations_m={elevations_m!r}: must be a sequence of "
                             "elevations in metres") from None
    if not elevations:
        raise ParameterError("cable_elevations_m=[]: give at least one elevation")
    y_low, y_high = float(net.nodes[:, 1].min()), float(net.nodes[:, 1].max())
    for k, e in enumerate(elevations):
        try:
            check_range(f"cable_elevations_m[{k}]", e, y_low, y_high)
        except ParameterError as err:
            raise ParameterError(f"{err}: outside the net, whose node rows span "
                                 f"y = {y_low:g} to {y_high:g} m") from None
    return [float(e) for e in elevations]

