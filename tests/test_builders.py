"""Barrier builders: geometry, topology, anchors, cables, counts vs Table 3, validation."""
import dataclasses
import io
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from barrier_builders.barrier_types import PAPER_CABLE_BONDS, PAPER_COUNTS, build_barrier, report_counts
from barrier_builders.lattices import diamond_net, hexagonal_net, rectangular_net
from barrier_builders.reinforce import evenly_spaced_elevations_m, with_anchors, with_cables
from base.families import BARRIER_TYPES
from base.validate import ParameterError
from barrier_builders.net import (COMPONENTS, EDGES, cable_id_of_paper_number, component_index,
                                  paper_cable_number)

BUILDERS = {"hexagonal": hexagonal_net, "rectangular": rectangular_net, "diamond": diamond_net}
D1, D2, W, H = 0.02, 0.04, 1.2, 1.06
TOL = 1e-9  # metres: round-off only


def small(builder, **kw):
    return builder(**{"width_m": 0.4, "height_m": 0.3, **kw})


def min_distance_m(points, chunk=256):
    best = math.inf
    for start in range(0, len(points), chunk):
        d = np.linalg.norm(points[start:start + chunk, None, :] - points[None, :, :], axis=2)
        d[np.arange(d.shape[0]), np.arange(start, start + d.shape[0])] = math.inf
        best = min(best, float(d.min()))
    return best


def connected_components(n, bonds):
    parent = list(range(n))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    for a, b in bonds:
        parent[root(a)] = root(b)
    return len({root(i) for i in range(n)})


def levels(net):
    """{y: node indices sorted by z} from the coordinates alone."""
    ys = np.round(net.nodes[:, 1] / TOL) * TOL
    return {y: (idx := np.flatnonzero(ys == y))[np.argsort(net.nodes[idx, 2])]
            for y in np.unique(ys)}


@pytest.mark.parametrize("pattern", BUILDERS)
@pytest.mark.parametrize("d1, d2", [(D1, D2), (0.03, 0.05), (0.011, 0.011)])
def test_spacing_is_d1_between_levels_and_d2_within(pattern, d1, d2):
    net = small(BUILDERS[pattern], d1_m=d1, d2_m=d2)
    assert np.allclose(np.diff(sorted(levels(net))), d1, atol=TOL)
    for nodes in levels(net).values():
        assert np.allclose(np.diff(net.nodes[nodes, 2]), d2, atol=TOL)
    assert np.allclose(net.nodes[:, 0], 6.0)
    # bond lengths: vertical d1, horizontal d2, slanted sqrt(d1^2 + (d2/2)^2), nothing else
    allowed = {"hexagonal": [d1, math.hypot(d1, d2 / 2)], "rectangular": [d1, d2],
               "diamond": [math.hypot(d1, d2 / 2)]}[pattern]
    lengths = net.bond_lengths_m()
    assert np.all(np.min(np.abs(lengths[:, None] - np.array(allowed)[None, :]), axis=1) < TOL)


@pytest.mark.parametrize("pattern", BUILDERS)
def test_nodes_never_touch_and_stay_inside_the_channel(pattern):
    r = 0.005
    net = BUILDERS[pattern]()
    gap = min_distance_m(net.nodes)
    # closest pairs by geometry: hexagonal/rectangular d1 (twist, vertical), diamond
    # min(d2, 2 d1, slanted); all exceed a node diameter 2 r = 0.01 m by a factor 2
    expected = min(D1, D2) if pattern != "diamond" else min(D2, 2 * D1, math.hypot(D1, D2 / 2))
    assert gap == pytest.approx(expected)
    assert gap >= 2 * r * 1.5
    assert net.nodes[:, 2].min() - r >= 0 and net.nodes[:, 2].max() + r <= W
    assert net.nodes[:, 1].min() - r >= -TOL
    # spacing barely above a diameter still keeps the nodes apart
    tight = small(BUILDERS[pattern], d1_m=0.0101, d2_m=0.0101)
    assert min_distance_m(tight.nodes) >= 2 * r * (1 + 1e-3)


def test_nodes_touch_with_an_explicit_failure():
    for name in ("d1_m", "d2_m"):
        with pytest.raises(ParameterError, match=name):
            hexagonal_net(**{name: 0.01})  # exactly one diameter: the nodes would touch


@pytest.mark.parametrize("name", BARRIER_TYPES)
def test_bonds_are_valid_unique_and_the_net_is_connected(name):
    params = {"width_m": 3.0, "height_m": 5.2} if name == "group_III" else {}
    net = build_barrier(name, **params)
    n = net.node_count
    assert net.bonds.min() >= 0 and net.bonds.max() < n
    assert np.all(net.bonds[:, 0] < net.bonds[:, 1])
    for k in range(len(COMPONENTS)):
        pairs = net.bonds[net.bond_component == k]
        assert len(np.unique(pairs, axis=0)) == len(pairs)
    assert connected_components(n, net.bonds) == 1
    assert set(np.unique(net.bond_component)) <= set(range(len(COMPONENTS)))
    assert np.all((net.cable_id >= 0) == (net.bond_component == component_index("cable")))


def test_arrays_are_read_only_and_composition_returns_new_nets():
    net = hexagonal_net(anchor_edges=())
    with pytest.raises(ValueError):
        net.nodes[0, 0] = 1.0
    anchored = with_anchors(net, ("top",))
    assert not net.anchored.any() and anchored.anchored.any()
    with pytest.raises(dataclasses.FrozenInstanceError):
        net.width_m = 2.0


def cable_elevation_m(net, cable):
    return net.nodes[net.bonds[net.cable_id == cable][0, 0], 1]


def expected_edge_nodes(net, edge):
    """Edge nodes from the coordinates alone: lowest/highest level, first/last of a level."""
    lv = levels(net)
    if edge in ("bottom", "top"):
        return set(lv[min(lv) if edge == "bottom" else max(lv)])
    return {int(nodes[0] if edge == "left" else nodes[-1]) for nodes in lv.values()}


@pytest.mark.parametrize("pattern", BUILDERS)
@pytest.mark.parametrize("edges", [(), ("bottom",), ("left", "right"),
                                   ("bottom", "left", "right"), EDGES])
def test_anchors_are_exactly_the_requested_edges(pattern, edges):
    net = small(BUILDERS[pattern], anchor_edges=edges)
    expected = set().union(*[expected_edge_nodes(net, e) for e in edges]) if edges else set()
    assert set(np.flatnonzero(net.anchored)) == expected
    assert net.anchor_edges == tuple(e for e in EDGES if e in edges)
    for e in EDGES:
        assert set(net.edge_nodes(e)) == expected_edge_nodes(net, e)


def test_default_anchors_are_bottom_and_lateral_edges():
    net = build_barrier("I")
    assert net.anchor_edges == ("bottom", "left", "right")
    n_levels = round(net.height_m / D1) + 1
    n_full = int(W / D2 + 1e-9)
    # corners shared by the bottom level and the lateral edges
    assert net.counts()["anchored"] == n_full + 2 * n_levels - 2


@pytest.mark.parametrize("pattern", BUILDERS)
def test_cables_follow_the_nearest_level_from_side_to_side(pattern):
    net = BUILDERS[pattern](anchor_edges=())
    elevations = [0.9, 0.2, 0.53]
    cabled = with_cables(net, elevations)
    assert cabled.cable_count == 3
    cable_y = []
    for cable in range(3):
        bonds = cabled.bonds[cabled.cable_id == cable]
        ys = cabled.nodes[bonds, 1]
        assert np.allclose(ys, ys[0, 0], atol=TOL)  # one level
        cable_y.append(ys[0, 0])
        nodes = np.unique(bonds)
        level = levels(cabled)[min(levels(cabled), key=lambda y: abs(y - ys[0, 0]))]
        assert set(nodes) == set(level)  # every node of the level, edge to edge
        assert len(bonds) == len(level) - 1
        assert np.allclose(cabled.bond_lengths_m()[cabled.cable_id == cable], D2)
    # numbered from the bottom; each within half a level spacing of its elevation
    assert np.all(np.diff(cable_y) > 0)
    assert np.all(np.abs(np.array(cable_y) - np.sort(elevations)) <= D1 / 2 + TOL)
    # the net's own bonds are untouched
    assert np.array_equal(cabled.bonds[:len(net.bonds)], net.bonds)
    assert paper_cable_number(0) == 1 and cable_id_of_paper_number(2) == 1


def test_cable_coincides_with_a_net_bond_only_in_the_rectangular_net():
    for pattern in ("hexagonal", "diamond"):
        assert len(with_cables(BUILDERS[pattern](), [0.5]).coinciding_pairs()) == 0
    rect = with_cables(rectangular_net(), [0.5])
    cable_pairs = rect.bonds[rect.cable_id == 0]
    assert {tuple(p) for p in rect.coinciding_pairs()} == {tuple(p) for p in cable_pairs}


def test_cables_added_later_are_renumbered_from_the_bottom():
    net = with_cables(with_cables(hexagonal_net(), [0.8]), [0.2])
    assert cable_elevation_m(net, 0) < cable_elevation_m(net, 1)
    with pytest.raises(ParameterError, match="two cables"):
        with_cables(net, [0.805])


@pytest.mark.parametrize("elevations", [[-0.1], [1.2], [0.5, 2.0]])
def test_cable_outside_the_net_fails(elevations):
    with pytest.raises(ParameterError, match=r"cable_elevations_m\[\d\].*outside the net"):
        with_cables(hexagonal_net(), elevations)


def test_barrier_iii_cables_split_the_height_in_four():
    net = build_barrier("III")
    y_low = net.nodes[:, 1].min()
    for cable, quarter in enumerate((1, 2, 3)):
        y = cable_elevation_m(net, cable)
        assert abs(y - (y_low + quarter * net.height_m / 4)) <= D1 / 2 + TOL


def test_group_iii_six_cables_one_metre_apart():
    net = build_barrier("group_III", width_m=4.0, height_m=6.0)
    assert net.anchor_edges == ("left", "right")
    ys = [cable_elevation_m(net, c) for c in range(6)]
    # each cable sits on the level nearest its ideal elevation: spacing off by at most d1
    assert np.all(np.abs(np.diff(ys) - 1.0) <= D1 + TOL)
    assert net.width_m == pytest.approx(4.0 - D2)
    with pytest.raises(ParameterError, match="cable_spacing_m"):
        build_barrier("group_III", width_m=4.0, height_m=4.0)  # 5 m of cables on a 4 m net
    with pytest.raises(ParameterError, match="height_m"):
        build_barrier("group_III", width_m=4.0)


def test_counts_against_table_3():
    """Tolerance from the geometry: a different rounding of the height or width changes at
    most one twist layer (n_full = 30 twists) and one gap (2 (n_full - 1) = 58 slanted
    bonds). The lattice in lattices.py reproduces Table 3 exactly; the cable footnote (87
    bonds) cannot be met by one level of this net, which holds at most n_full nodes."""
    out = io.StringIO()
    table = report_counts(file=out)
    print(out.getvalue())
    n_full = int(W / D2 + 1e-9)
    tolerance = {"single_wire": 2 * (n_full - 1), "double_twist": n_full, "cables": 0}
    for name, (ours, paper) in table.items():
        for key, tol in tolerance.items():
            assert abs(ours[key] - paper[key]) <= tol, (name, key, ours[key], paper[key])
    assert table["I"][0]["single_wire"] + table["I"][0]["double_twist"] == 2305
    net = build_barrier("III")
    per_cable = [int(np.count_nonzero(net.cable_id == c)) for c in range(3)]
    print("bonds per cable:", per_cable, "paper:", PAPER_CABLE_BONDS)
    assert all(n_full - 2 <= k <= n_full - 1 for k in per_cable)
    assert set(PAPER_COUNTS) == {"I", "II", "III"}


def test_other_nets_counts_from_geometry():
    n_full, n_levels = 30, 54
    horizontal, vertical = n_levels * (n_full - 1), (n_levels - 1) * n_full
    assert rectangular_net().counts()["single_wire"] == horizontal + vertical
    assert diamond_net().counts()["single_wire"] == (n_levels - 1) * 2 * (n_full - 1)
    h148 = hexagonal_net(height_m=1.48)
    assert h148.height_m == pytest.approx(1.46)  # 75 levels rounded to 74: whole twists
    assert h148.requested_height_m == 1.48


@pytest.mark.parametrize("builder, kwargs, name", [
    (hexagonal_net, {"d1_m": 0.009}, "d1_m"),
    (hexagonal_net, {"d2_m": 0.005}, "d2_m"),
    (rectangular_net, {"node_radius_m": 0.0}, "node_radius_m"),
    (diamond_net, {"node_radius_m": 0.02}, "d1_m"),  # d1 = 0.02 < diameter 0.04
    (hexagonal_net, {"width_m": 0.07}, "width_m"),
    (hexagonal_net, {"height_m": 0.05}, "height_m"),
    (rectangular_net, {"height_m": -1.0}, "height_m"),
    (diamond_net, {"x0_m": float("nan")}, "x0_m"),
    (hexagonal_net, {"y0_m": 0.0}, "y0_m"),
    (hexagonal_net, {"width_m": "wide"}, "width_m"),
    (hexagonal_net, {"anchor_edges": "bottom"}, "anchor_edges"),
    (hexagonal_net, {"anchor_edges": ("bottom", "front")}, "anchor_edges"),
    (hexagonal_net, {"double_twists": "yes"}, "double_twists"),
])
def test_invalid_arguments_name_the_parameter(builder, kwargs, name):
    with pytest.raises(ParameterError) as err:
        builder(**kwargs)
    message = str(err.value)
    assert name in message and repr(next(iter(kwargs.values())))[:6] in message


def test_registry_rejects_unknown_names_and_parameters():
    with pytest.raises(ParameterError) as err:
        build_barrier("IV")
    for valid in ("I", "II", "III", "hexagonal", "rectangular", "diamond"):
        assert repr(valid) in str(err.value)
    with pytest.raises(ParameterError, match="double_twists"):
        build_barrier("I", double_twists=True)  # fixed by the type
    with pytest.raises(ParameterError, match="cable_count"):
        build_barrier("II", cable_count=-1)
    with pytest.raises(ParameterError, match="cable_elevations_m"):
        build_barrier("II", cable_count=2, cable_elevations_m=[0.5])
    with pytest.raises(ParameterError, match="cable_evaluations_m"):
        build_barrier("II", cable_evaluations_m=[0.5])
    assert build_barrier("rectangular", cable_count=2).cable_count == 2
    assert build_barrier("III", cable_elevations_m=[0.5]).cable_count == 1
    assert len(evenly_spaced_elevations_m(hexagonal_net(), 3)) == 3


def test_builders_do_not_import_yade():
    code = ("import sys, barrier_builders.barrier_types as b; b.build_barrier('III'); "
            "assert not any(m.split('.')[0] == 'yade' for m in sys.modules), 'yade imported'")
    env = {**os.environ, "PYTHONPATH": os.path.dirname(os.path.dirname(os.path.abspath(__file__)))}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
