"""Fluid volume fraction eps_f per cell from the particles (and the particle -> cell weights
that the exchange reuses for the drag coefficient and the fluid velocity a particle sees).

Methods (POROSITY_METHODS):
    centre   a particle's whole volume goes to the cell of its centre (weight 1);
    divided  the volume is spread over the cells the sphere overlaps, by the fraction of a fixed
             set of equal-weight sample points (unit_ball_samples) that fall in each cell;
    caps     the same spread, each cell's share the product over the three axes of the sphere's
             exact share in the cell's slab (spherical caps): continuous in the position, so a
             creeping grain changes eps_f smoothly instead of a sample at a time;
    none     eps_f = 1 everywhere (nothing deposited); particles still see their centre's cell.

A particle whose centre is outside the mesh contributes nothing and is counted (n_outside); with
divided, sample points of an inside particle that poke out of the box (a grain pressed into a
wall) are put in the nearest boundary cell, so every inside particle's weights sum to 1 and
sum((1 - eps_f) V_cell) = sum(V_p) over inside particles, before clamping, to rounding.
eps_f is then clamped to [eps_f_min, 1]; the number of clamped cells is returned (n_clamped).

Accuracy of divided (n samples, default 512): the samples are built so that their projection on
each axis sits exactly at the n quantile midpoints of the ball's marginal (3/4)(1 - x^2); the
fraction of a sphere cut by ONE cell face (axis-aligned plane) is therefore within 1/(2n) of
the exact cap fraction (1e-3 at n = 512), at any offset. Cuts by two or three faces (edges and
corners) are not exact; the tests hold them to twice the standard error of as many independent
uniform samples, sqrt(p (1 - p) / n) for a share p.
The rank transform moves a few samples up to 2 % of r outside the sphere.
Accuracy of caps: a slab's share (the sum over the cells of one slab) is exact for any size;
so is a cell's share when one face cuts the sphere. Across an edge or a corner the product
of the per-axis shares differs from the exact share by up to 0.009 (edge) and 0.025 (corner)
of the sphere's volume. Its weights move by at most 0.75 dx / r per axis when the sphere moves
by dx: no steps in time, hence no pressure pulses from single samples crossing a face. A sphere larger
than a cell is spread with the same n samples: each cell's share is then good to about
1/(2n) per face crossing its slab, i.e. coarse when d/dx approaches n^(1/3) (~8 at n = 512).
"""
import functools
import math
from dataclasses import dataclass

import numpy as np

from base.constants import sphere_volume_m3
from base.families import DEFAULT_POROSITY, POROSITY_METHODS
from base.fluid import EPS_F_MIN
from base.validate import ParameterError, check_int, check_range

DEFAULT_N_SAMPLES = 512
_CHUNK_POINTS = 2_000_000       # sample points processed at once (memory ~ 100 MB)

# --------------------------------------------------------------------------- sample points


def _r3(n):
    """Roberts' R3 additive recurrence: a low-discrepancy sequence in [0, 1)^3."""
    g = 1.22074408460575947536          # real root of x^4 = x + 1
    a = np.array([1 / g, 1 / g ** 2, 1 / g ** 3])
    return (0.5 + np.arange(1, n + 1)[:, None] * a) % 1.0


def _ball_marginal_inverse(u):
    """x with F(x) = u for the unit ball's marginal F(x) = (2 + 3x - x^3)/4 on [-1, 1]."""
    return 2 * np.cos(np.arccos(1 - 2 * np.asarray(u)) / 3 - 2 * math.pi / 3)


@functools.lru_cache(maxsize=8)
def _samples(n):
    c = 2 * _r3(2 * n) - 1                                # 52 % of the cube is the ball
    c = c[(c ** 2).sum(axis=1) <= 1][:n]
    out = np.empty_like(c)
    for ax in range(3):                                   # rank -> quantile midpoint
        rank = np.argsort(np.argsort(c[:, ax], kind="stable"), kind="stable")
        out[:, ax] = _ball_marginal_inverse((rank + 0.5) / n)
    out.setflags(write=False)
    return out


def unit_ball_samples(n=DEFAULT_N_SAMPLES):
    """n quasi-uniform points in the unit ball, each standing for volume 1/n of it (read-only)."""
    check_int("porosity.n_samples", n, 8, 1_000_000)
    return _samples(int(n))


# --------------------------------------------------------------------------- weights
@dataclass
class CellWeights:
    """Sparse particle -> cell weights: rows (particle[m], cell[m], weight[m]); the weights of
    each inside particle sum to 1, outside particles have no rows."""
    particle: np.ndarray
    cell: np.ndarray
    weight: np.ndarray
    n_particles: int
    n_cells: int
    inside: np.ndarray

    def scatter(self, per_particle):
        """Per-cell sum over particles of weight * value ((N,) or (N, k) -> (n_cells[, k]))."""
        q = np.asarray(per_particle, float)
        wq = q[self.particle] * (self.weight if q.ndim == 1 else self.weight[:, None])
        if q.ndim == 1:
            return np.bincount(self.cell, wq, minlength=self.n_cells)
        return np.column_stack([np.bincount(self.cell, wq[:, j], minlength=self.n_cells)
                                for j in range(q.shape[1])])

    def gather(self, per_cell):
        """Per-particle weighted mean of a cell field ((n_cells,) or (n_cells, k)); 0 outside."""
        q = np.asarray(per_cell, float)
        wq = q[self.cell] * (self.weight if q.ndim == 1 else self.weight[:, None])
        if q.ndim == 1:
            return np.bincount(self.particle, wq, minlength=self.n_particles)
        return np.column_stack([np.bincount(self.particle, wq[:, j], minlength=self.n_particles)
                                for j in range(q.shape[1])])


def _check_particles(positions_m, radii_m):
    p = np.asarray(positions_m, float).reshape(-1, 3)
    r = np.asarray(radii_m, float).reshape(-1)
    if r.shape[0] != p.shape[0]:
        raise ParameterError(f"particles: {p.shape[0]} positions but {r.shape[0]} radii")
    if r.size and not (np.all(np.isfinite(r)) and r.min() > 0):
        raise ParameterError(f"particles.radii_m: min {r.min():g}: allowed range is (0, inf)")
    if not np.all(np.isfinite(p)):
        raise ParameterError("particles.positions_m: must be finite")
    return p, r


def centre_weights(mesh, positions_m, radii_m):
    """Weight 1 on the cell of each particle's centre; centres outside the mesh get no row."""
    p, r = _check_particles(positions_m, radii_m)
    cell = mesh.cell_index(p)
    inside = cell >= 0
    idx = np.flatnonzero(inside)
    return CellWeights(idx, cell[idx], np.ones(idx.size), p.shape[0], mesh.n_cells, inside)


@functools.lru_cache(maxsize=8)
def _rank_tables(n):
    """The samples' coordinates sorted per axis, and for each axis pair (a, b) the table
    T[i, j] of how many samples have their a-rank >= i and their b-rank >= j ((n+1, n+1))."""
    s = _samples(n)
    rank = np.argsort(np.argsort(s, axis=0, kind="stable"), axis=0, kind="stable")
    tables = {}
    for a, b in ((0, 1), (0, 2), (1, 2)):
        m = np.zeros((n + 1, n + 1), np.int64)
        np.add.at(m, (rank[:, a], rank[:, b]), 1)
        tables[a, b] = m[::-1, ::-1].cumsum(axis=0).cumsum(axis=1)[::-1, ::-1]
    return np.sort(s, axis=0), tables


def _octant_counts(s, thr):
    """(k, 8) number of the samples ``s`` beyond the thresholds ``thr`` (k, 3) on each axis,
    per octant (bit a set: s_a > thr_a; inf: no face on that axis). The same counts as testing
    every sample, from the per-axis ranks and the pair tables, by inclusion-exclusion; only the
    particles cut by three faces test their samples against all three at once."""
    n = s.shape[0]
    ordered, tables = _rank_tables(n)
    first = np.column_stack([np.searchsorted(ordered[:, a], thr[:, a], side="right") for a in range(3)])
    single = n - first                                              # s_a > thr_a
    pair = {ab: tables[ab][first[:, ab[0]], first[:, ab[1]]] for ab in tables}
    triple = np.zeros(len(thr), np.int64)
    corner = np.flatnonzero(np.all(np.isfinite(thr), axis=1))
    for a in range(0, corner.size, max(1, _CHUNK_POINTS // n)):
        c = corner[a:a + max(1, _CHUNK_POINTS // n)]
        triple[c] = np.count_nonzero(np.all(s[None, :, :] > thr[c, None, :], axis=2), axis=1)
    x, y, z = single.T
    xy, xz, yz = pair[0, 1], pair[0, 2], pair[1, 2]
    return np.column_stack([n - x - y - z + xy + xz + yz - triple, x - xy - xz + triple,
                            y - xy - yz + triple, xy - triple, z - xz - yz + triple,
                            xz - triple, yz - triple, triple])


def divided_weights(mesh, positions_m, radii_m, n_samples=DEFAULT_N_SAMPLES):
    """Weights = fraction of the particle's sample points in each cell (see module docstring)."""
    p, r = _check_particles(positions_m, radii_m)
    s = unit_ball_samples(n_samples)
    n_s = s.shape[0]
    s_ext = np.abs(s).max(axis=0)                                   # per-axis sample reach
    inside = mesh.inside(p)
    idx = np.flatnonzero(inside)
    lo = mesh.ijk_of(p[idx] - r[idx, None] * s_ext)
    hi = mesh.ijk_of(p[idx] + r[idx, None] * s_ext)
    span = (hi - lo).max(axis=1) + 1                                # local cube side, cells
    rows_p, rows_c, rows_w = [], [], []
    one = span == 1                                                 # wholly in one cell
    rows_p.append(idx[one])
    rows_c.append(mesh.flat_index(lo[one]))
    rows_w.append(np.ones(int(one.sum())))
    two = np.flatnonzero(span == 2)                                 # the common case: one
    step = max(1, _CHUNK_POINTS // n_s)                             # face per axis at most
    if two.size:
        face = np.array(mesh.origin_m) + (lo[two] + 1) * np.array(mesh.cell_size_m)
        with np.errstate(invalid="ignore"):
            thr = np.where(hi[two] > lo[two], (face - p[idx[two]]) / r[idx[two], None], np.inf)
        counts = _octant_counts(s, thr)
        row, loc = np.nonzero(counts)
        ijk = lo[two[row]] + np.column_stack([loc & 1, (loc >> 1) & 1, loc >> 2])
        rows_p.append(idx[two[row]])
        rows_c.append(mesh.flat_index(ijk))
        rows_w.append(counts[row, loc] / n_s)
    for m in np.unique(span[span > 2]):
        grp = np.flatnonzero(span == m)
        m3 = int(m) ** 3
        for a in range(0, grp.size, step):
            g = grp[a:a + step]
            pts = p[idx[g], None, :] + r[idx[g], None, None] * s[None, :, :]
            off = np.clip(mesh.ijk_of(pts) - lo[g, None, :], 0, m - 1)
            local = off[..., 0] + m * (off[..., 1] + m * off[..., 2])
            key = (np.arange(g.size)[:, None] * m3 + local).ravel()
            counts = np.bincount(key, minlength=g.size * m3).reshape(g.size, m3)
            row, loc = np.nonzero(counts)
            ijk = lo[g[row]] + np.column_stack([loc % m, (loc // m) % m, loc // (m * m)])
            rows_p.append(idx[g[row]])
            rows_c.append(mesh.flat_index(ijk))
            rows_w.append(counts[row, loc] / n_s)
    part = np.concatenate(rows_p)
    order = np.argsort(part, kind="stable")
    return CellWeights(part[order], np.concatenate(rows_c)[order], np.concatenate(rows_w)[order],
                       p.shape[0], mesh.n_cells, inside)


def _ball_marginal(x):
    """Share of the unit ball below the plane at x (its marginal CDF (2 + 3x - x^3)/4)."""
    x = np.clip(x, -1.0, 1.0)
    return 0.5 + x * (0.75 - 0.25 * x * x)


def _product_rows(share, nx, ny):
    """(row, flat cell offset, weight) of the nonzero products of per-axis slab shares
    ``share`` (G, m, 3), row-major (by particle) with z fastest."""
    k = np.arange(share.shape[1])
    w = (share[:, :, None, None, 0] * share[:, None, :, None, 1]
         * share[:, None, None, :, 2]).reshape(len(share), share.shape[1] ** 3)
    a, b, c = np.meshgrid(k, k, k, indexing="ij")
    offset = (a + nx * (b + ny * c)).ravel()
    row, loc = np.nonzero(w > 0.0)
    return row, offset[loc], w[row, loc]


def cap_weights(mesh, positions_m, radii_m):
    """Weights = product over the three axes of the exact share of the sphere in each cell's
    slab (see the module docstring): continuous in the position, summing to 1."""
    p, r = _check_particles(positions_m, radii_m)
    inside = mesh.inside(p)
    idx = np.flatnonzero(inside)
    pi, ri = p[idx], r[idx]
    lo = mesh.ijk_of(pi - ri[:, None])
    span = (mesh.ijk_of(pi + ri[:, None]) - lo).max(axis=1) + 1
    origin, size = np.array(mesh.origin_m), np.array(mesh.cell_size_m)
    n_xyz = np.array(mesh.n_cells_xyz)
    nx, ny, _ = mesh.n_cells_xyz
    base = mesh.flat_index(lo)
    # a sphere within two slabs of every axis is cut by one face per axis, the one above its
    # lowest slab: its share below that face is the whole slab's (none past the last cell)
    g = np.flatnonzero(span <= 2)
    above = lo[g] + 1
    below = np.where(above >= n_xyz, 1.0, _ball_marginal((origin + above * size - pi[g]) / ri[g, None]))
    row, offset, w = _product_rows(np.stack([below, 1.0 - below], axis=1), nx, ny)
    rows_p, rows_c, rows_w = [idx[g[row]]], [base[g[row]] + offset], [w]
    for m in np.unique(span[span > 2]):
        g = np.flatnonzero(span == m)
        faces = lo[g, None, :] + np.arange(int(m) + 1)[None, :, None]   # (G, m + 1, 3) slab faces
        # the mesh's outer faces move to infinity: the part of a sphere pressed into a wall
        # stays in the boundary cell, and the slabs past it get none
        x = np.where(faces <= 0, -np.inf, np.where(faces >= n_xyz, np.inf, origin + faces * size))
        share = np.diff(_ball_marginal((x - pi[g, None, :]) / ri[g, None, None]), axis=1)   # (G, m, 3)
        row, offset, w = _product_rows(share, nx, ny)
        rows_p.append(idx[g[row]])
        rows_c.append(base[g[row]] + offset)
        rows_w.append(w)
    part, cell, weight = (np.concatenate(rows) for rows in (rows_p, rows_c, rows_w))
    if len(rows_p) > 1:     # each group is in particle order, not their concatenation
        order = np.argsort(part, kind="stable")
        part, cell, weight = part[order], cell[order], weight[order]
    return CellWeights(part, cell, weight, p.shape[0], mesh.n_cells, inside)


@dataclass(frozen=True)
class PorosityMethod:
    """weights(mesh, positions_m, radii_m, n_samples) -> CellWeights; deposits_volume False
    leaves eps_f = 1."""
    weights: object
    deposits_volume: bool = True


POROSITY_METHODS.register("centre", PorosityMethod(
    lambda mesh, p, r, n_samples: centre_weights(mesh, p, r)))
POROSITY_METHODS.register("divided", PorosityMethod(divided_weights))
POROSITY_METHODS.register("caps", PorosityMethod(
    lambda mesh, p, r, n_samples: cap_weights(mesh, p, r)))
POROSITY_METHODS.register("none", PorosityMethod(
    lambda mesh, p, r, n_samples: centre_weights(mesh, p, r), deposits_volume=False))


# --------------------------------------------------------------------------- eps_f
@dataclass
class PorosityResult:
    eps_f: np.ndarray               # (n_cells,) clamped to [eps_f_min, 1]
    eps_f_unclamped: np.ndarray     # (n_cells,) 1 - solid volume / cell volume
    solid_volume_m3: np.ndarray     # (n_cells,) particle volume deposited in each cell
    n_clamped: int                  # cells with eps_f_unclamped < eps_f_min
    n_outside: int                  # particles whose centre is outside the mesh (ignored)
    weights: CellWeights


def particle_volumes_m3(radii_m):
    return sphere_volume_m3(np.asarray(radii_m, float))


def fluid_fraction(mesh, positions_m, radii_m, method=DEFAULT_POROSITY, eps_f_min=EPS_F_MIN,
                   n_samples=DEFAULT_N_SAMPLES):
    """eps_f per cell of mesh (a mapping.BoxMesh) for spheres at positions_m (N, 3), radii_m (N,)."""
    meth = POROSITY_METHODS.get(method)
    check_range("fluid.eps_f_min", eps_f_min, 0.0, 1.0, lo_open=True, hi_open=True)
    w = meth.weights(mesh, positions_m, radii_m, n_samples)
    if meth.deposits_volume:
        solid = w.scatter(particle_volumes_m3(np.asarray(radii_m, float).reshape(-1)))
    else:
        solid = np.zeros(mesh.n_cells)
    raw = 1.0 - solid / mesh.volumes()
    n_clamped = int(np.count_nonzero(raw < eps_f_min))
    return PorosityResult(np.clip(raw, eps_f_min, 1.0), raw, solid, n_clamped,
                          int(np.count_nonzero(~w.inside)), w)
