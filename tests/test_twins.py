"""Tier 1: studies.twins compares two groups of twin runs by their means and spreads."""
import numpy as np

import studies.twins as T


def test_a_difference_is_beyond_the_spreads_only_when_it_exceeds_both(monkeypatch):
    base = np.array([[100.0, 10.0, 1.0, 0.9, 0.1, 1e7, 50.0], [110.0, 11.0, 1.0, 0.9, 0.1, 1e7, 50.0]])
    moved = base * np.array([1.5, 1.02, 1.0, 1.0, 1.0, 1.06, 1.0])
    monkeypatch.setattr(T, "group_values", lambda d, tags: {"a": base, "b": moved}[tags[0]])
    monkeypatch.setattr(T, "group_reads", lambda d, tags: ["every bond at every report"])
    text = T.table("unused", {"ref": ["a"], "new": ["b"]})
    rows = {line.split(" | ")[0].lstrip("| "): line for line in text.splitlines() if line.startswith("| ")}
    # peak: means 105 and 157.5 (+50 %), spreads 2/21 = 9.5 %: beyond
    assert "+50.0 % (beyond the spreads)" in rows["peak force [N]"]
    assert "(9.5 %)" in rows["peak force [N]"]
    # 50 ms peak: +2 % against a 9.5 % spread: within
    assert "+2.0 % (within the spreads)" in rows["peak of 50 ms mean [N]"]
    assert T.spread(base)[0] == (110 - 100) / 105
    # the largest bond stress: +6 % against two spreads of 0: beyond
    assert "+6.0 % (beyond the spreads)" in rows["largest bond stress, Eq. 22 [Pa]"]


def test_groups_whose_ranges_do_not_overlap_are_said_so(monkeypatch):
    ref = np.array([[100.0, 10.0, 400.0, 0.9, 0.1, 1e7, 50.0], [140.0, 11.0, 460.0, 0.9, 0.1, 1e7, 50.0]])
    new = np.array([[104.0, 10.5, 470.0, 0.9, 0.1, 1e7, 50.0], [150.0, 10.6, 500.0, 0.9, 0.1, 1e7, 50.0]])
    monkeypatch.setattr(T, "group_values", lambda d, tags: {"a": ref, "b": new}[tags[0]])
    monkeypatch.setattr(T, "group_reads", lambda d, tags: ["every bond at every report"])
    rows = {line.split(" | ")[0].lstrip("| "): line for line in T.table("unused", {"ref": ["a"], "new": ["b"]}).splitlines()}
    # stationary: +11.2 % against spreads of 14 % and 6.2 %, 470-500 above 400-460
    assert "(within the spreads; no run of one in the other's range)" in rows["stationary force [N]"]
    assert "+5.8 % (within the spreads) |" in rows["peak force [N]"]      # 104-150 overlaps 100-140


def test_where_the_largest_bond_force_peaked_is_read_from_its_positions():
    """The height of the net's largest bond at its peak, and the largest while it sat above
    half the net's height (net from y0 = 0.005 m, 1.0 m high: its upper half above 0.505 m)."""
    import studies.runs as R
    geom = {"y0_m": 0.005, "height_m": 1.0}
    bonds = {"max_bond_force_N": np.array([100.0, 300.0, 600.0, 250.0]),
             "max_bond_position_m": np.array([[6.0, 0.9, 0.5], [6.0, 0.8, 0.5], [6.0, 0.015, 0.5], [6.0, 0.3, 0.5]])}
    height, upper = R.largest_bond_heights(bonds, geom)
    assert abs(height - 0.010) < 1e-12           # 0.015 m over the lowest nodes' 0.005 m
    assert upper == 300.0                        # the reports at 0.9 and 0.8 m: 100 and 300 N
    bonds["max_bond_position_m"][:2, 1] = 0.4    # never above 0.505 m
    assert R.largest_bond_heights(bonds, geom)[1] == 0.0
    assert np.isnan(R.largest_bond_heights({}, geom)[0])


def test_groups_whose_bond_stresses_were_read_differently_are_said_not_to_compare(monkeypatch):
    values = np.array([[100.0, 10.0, 1.0, 0.9, 0.1, 1e7, 50.0]])
    monkeypatch.setattr(T, "group_values", lambda d, tags: values)
    monkeypatch.setattr(T, "group_reads", lambda d, tags: {"a": ["at checks"], "b": ["every report"]}[tags[0]])
    text = T.table("unused", {"old": ["a"], "new": ["b"]})
    assert "not read alike in every run" in text and "old: at checks; new: every report" in text
    monkeypatch.setattr(T, "group_reads", lambda d, tags: ["every report"])
    assert "not read alike" not in T.table("unused", {"old": ["a"], "new": ["b"]})
