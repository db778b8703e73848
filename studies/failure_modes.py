"""Failure mode of a barrier from its break log (SPEC "What the studies measure", the paper's
Figs. 12-13), read from where and in which order bonds broke.

Modes: ``"I"`` breakage starts at the bottom edge (and spreads to the lateral edges), ``"II"``
breakage starts in the centre of the net, ``"III"`` both at once, ``"IV"`` excessive
deformation without breakage, ``"none"`` intact with moderate deformation.

The rule (``classify``), with its parameters' defaults:

1. No break (an empty or missing log): ``"IV"`` if ``max_elongation_m >
   deformation_fraction * height_m`` (default 0.25: the net bulged by more than a quarter of
   its height), else ``"none"``.
2. Otherwise each break is placed on the net by its position normalised by the net's extent:
   eta = (y - y0) / height (0 at the bottom edge, 1 at the top), zeta = (z - z0) / width
   (0 and 1 at the lateral edges). Its distance to the nearest anchored edge is
   d = min(eta, zeta, 1 - zeta) (the top edge is free and does not count). A break is an
   *edge* break if d <= ``edge_band`` (default 0.2), a *centre* break otherwise. Positions
   outside the net (a bond pulled beyond its initial extent) are clipped to [0, 1] first.
3. The *initiation set* is the first k breaks in time (ties by log order),
   k = min(N, max(``min_initial``, ceil(``initial_fraction`` * N))), N the number of breaks
   (defaults: min_initial = 3, initial_fraction = 0.1). Let e and c be the fractions of
   edge and centre breaks in it (e + c = 1).
4. ``"III"`` if both e >= ``mixed_fraction`` and c >= ``mixed_fraction`` (default 0.25:
   at least a quarter of the initiation set in each region); else ``"I"`` if e > c, else
   ``"II"``. Step 3 uses the time order only to choose the set; within it, "at once" means
   "in the same first k breaks".

A single break is its own initiation set: an edge break gives ``"I"``, a central one ``"II"``.
The explanation says where the set lies (bottom / lateral / centre counts) and whether later
breaks reached the lateral edges, so a mode ``"I"`` that never spread is visible as such.
"""
import math

import numpy as np

DEFAULTS = dict(edge_band=0.2, initial_fraction=0.1, min_initial=3, mixed_fraction=0.25,
                deformation_fraction=0.25)


def _column(log, name):
    if log is None:
        return np.zeros(0)
    return np.asarray(log[name] if name in log else [], dtype=float).ravel()


def normalised_positions(break_log, net_geometry):
    """(eta, zeta) of every break, clipped to [0, 1] (see the module docstring)."""
    y = _column(break_log, "y_m")
    z = _column(break_log, "z_m")
    g = net_geometry
    eta = (y - g.get("y0_m", 0.0)) / g["height_m"]
    zeta = (z - g.get("z0_m", 0.0)) / g["width_m"]
    return np.clip(eta, 0.0, 1.0), np.clip(zeta, 0.0, 1.0)


def classify(break_log, net_geometry, max_elongation_m, edge_band=DEFAULTS["edge_band"],
             initial_fraction=DEFAULTS["initial_fraction"], min_initial=DEFAULTS["min_initial"],
             mixed_fraction=DEFAULTS["mixed_fraction"],
             deformation_fraction=DEFAULTS["deformation_fraction"]):
    """(mode, explanation) for one run; the rule is the module docstring's.

    ``break_log``: a mapping with arrays ``time_s``, ``y_m``, ``z_m`` (the HDF5
    ``tables/break_log`` columns), or None. ``net_geometry``: ``height_m``, ``width_m`` and
    the bottom-left corner ``y0_m``, ``z0_m`` (default 0). ``max_elongation_m``: the largest
    elongation of the net along x over the run."""
    height = float(net_geometry["height_m"])
    t = _column(break_log, "time_s")
    n = len(t)
    if n == 0:
        limit = deformation_fraction * height
        if max_elongation_m is not None and np.isfinite(max_elongation_m) and max_elongation_m > limit:
            return "IV", (f"no bond broke; max elongation {max_elongation_m:.3g} m > "
                          f"{deformation_fraction:g} x height {height:.3g} m = {limit:.3g} m")
        el = "unknown" if max_elongation_m is None or not np.isfinite(max_elongation_m) else f"{max_elongation_m:.3g} m"
        return "none", (f"no bond broke; max elongation {el} <= {deformation_fraction:g} x height "
                        f"{height:.3g} m = {limit:.3g} m")
    eta, zeta = normalised_positions(break_log, net_geometry)
    d = np.minimum(eta, np.minimum(zeta, 1.0 - zeta))
    edge = d <= edge_band
    bottom = edge & (eta <= np.minimum(zeta, 1.0 - zeta))
    lateral = edge & ~bottom
    order = np.argsort(t, kind="stable")
    k = min(n, max(int(min_initial), int(math.ceil(initial_fraction * n))))
    first = order[:k]
    e = float(np.mean(edge[first]))
    c = 1.0 - e
    if e >= mixed_fraction and c >= mixed_fraction:
        mode = "III"
    elif e > c:
        mode = "I"
    else:
        mode = "II"
    later = order[k:]
    why = (f"{n} breaks; first {k} (from t = {t[first[0]]:.3g} s): {int(bottom[first].sum())} at the "
           f"bottom edge, {int(lateral[first].sum())} at a lateral edge, {int((~edge[first]).sum())} central "
           f"(edge band {edge_band:g} of height/width); edge share {e:.2f}, centre {c:.2f}, "
           f"mixed threshold {mixed_fraction:g}")
    if mode == "I":
        why += ("; later breaks reach the lateral edges" if lateral[later].any()
                else "; no later break at a lateral edge")
    return mode, why
