"""Debris packing generator: a poly-disperse sphere packing filling the debris block.

The block is L1 x H1 x W1 at the upstream end of the channel (SPEC "Frame"): x in [0, L1],
y in [0, H1] (y = 0 is the bed), z in [0, W1]. Every sphere lies inside the block and no two
spheres overlap (see "Overlap bound" below).

Method ("fire-inflated", METHOD_VERSION)
------------------------------------------
1. Counts. The requested solid volume phi * V_block is split by mass fraction (one density
   for all sizes, so mass fractions are volume fractions). For every size except the
   smallest the count is the floor or the ceiling of its real-valued count; the smallest
   size then takes the count that brings the total solid volume nearest to the target. Of the
   2^(K-1) floor/ceil combinations the one with the smallest worst mass-fraction error is
   kept (every size with a non-zero fraction gets at least one sphere). Hence
       |phi_achieved - phi|       <= v_min / (2 V_block)          (phi_tolerance)
       |f_achieved_k - f_k|        <= sum_j v_j / V_solid_achieved (mass_fraction_tolerance)
   with v_j the volume of one sphere of size j (proof in the docstrings of those functions).
2. Positions. Centres are drawn uniformly at random (numpy PCG64 from the seed) inside the
   block shrunk by each sphere's radius. At dense targets they overlap a lot.
3. Overlap removal. The harmonic soft-sphere energy
       U = 1/2 sum_pairs max(0, s(r_i + r_j) - |x_i - x_j|)^2 + 1/2 sum_walls max(0, ...)^2
   with radii inflated by s = 1 + INFLATION is minimised by FIRE (Bitzek et al. 2006) with
   Verlet neighbour lists from scipy's cKDTree. It stops as soon as the TRUE (uninflated)
   spheres are all separated from each other and from the six faces; the inflation makes
   this happen at a finite number of iterations. This is the standard "quench from random
   positions" protocol of jamming studies (O'Hern et al. 2003); it reaches any target below
   the jamming density of the mixture in the walled box (about 0.62-0.64 for the default
   block and the 0.04/0.08 m mixture, lower for blocks only a few big diameters wide).
   Pure numpy/scipy and single threaded: bit-for-bit reproducible from the seed.
   Near the jamming density a start may stay jammed through the iteration budget: it gets a
   second budget at the finer inflation FINE_INFLATION (which unjams it whenever the target is
   below that start's jamming density), and a start that still jams is replaced by the next
   draw of the seed's random streams, up to MAX_DRAWS starts. A target up to
   base.debris.estimated_max_solid_fraction is reached so (bench/packing_reach.py); DebrisSpec
   refuses any above it before packing. Packings reached by the first start are those of
   the method before these fallbacks.
4. Check. All pairs within r_i + r_j are searched again with a fresh KD-tree, and the
   containment is checked; a failure raises RuntimeError (never seen).

Overlap bound: ZERO. The returned spheres have |x_i - x_j| >= r_i + r_j for every pair and
r_i <= x_i <= L - r_i on every axis (exact float comparisons, checked after generation and
after every cache load); in dense packings many pairs nearly touch (gaps of the order of
INFLATION (r_i + r_j)). Loaded into YADE with E = 70 GPa Hertz-Mindlin and box walls, a
0.8 x 0.7 x 0.8 m block at phi = 0.6041 (2,420 spheres) had no real contact and zero velocity
after 200 steps.

Cost: ``bench/packing.py`` (spheres, iterations and wall time). Near the jamming density the
iterations depend on the seed; each jammed start costs two iteration budgets
(``max_iterations``: 30,000 + 2 N), an unreachable target MAX_DRAWS of them before the
ParameterError. Memory: a few pair arrays of
~10 N entries.

YADE: this module does not import YADE and never touches the global scene ``O``; it may be
called at any time, including while a simulation is set up. The caller puts the spheres into
its scene itself (e.g. ``utils.sphere(c, r, material=...)`` for each row).

Cache: packings are stored as .npz files named by a SHA-256 of (method version, diameters,
mass fractions, solid fraction, block, seed) in ``DEBRISFLOW_PACKING_CACHE`` or
``/var/cache/debrisflow/packings``; a hit returns the identical arrays with from_cache=True.
The density does not change the geometry and is not part of the key.
"""
import hashlib
import itertools
import json
import math
import os
import tempfile
import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from base.constants import sphere_volume_m3
from base.debris import PACKER_INFLATION, DebrisSpec, estimated_max_solid_fraction
from base.validate import ParameterError

METHOD_VERSION = "fire-inflated-1"
DEFAULT_CACHE_DIR = "/var/cache/debrisflow/packings"
CACHE_ENV = "DEBRISFLOW_PACKING_CACHE"

# Radii are inflated by this relative amount during the minimisation (see the module doc);
# a target still overlapping after the iteration budget gets a second budget at the finer one.
INFLATION = PACKER_INFLATION
FINE_INFLATION = 5.0e-4
# Random starts tried before a target is declared unreachable (the first is the seed's own).
MAX_DRAWS = 4
# FIRE time-step cap (unit mass, unit stiffness).
DT_MAX = 0.2


@dataclass(frozen=True)
class Packing:
    """A packing: pure data. Rows of centres_m / radii_m are sorted by size index
    (``species`` gives the index into spec.diameters_m)."""
    centres_m: np.ndarray
    radii_m: np.ndarray
    species: np.ndarray
    counts: tuple
    achieved_solid_fraction: float
    achieved_mass_fractions: tuple
    phi_tolerance: float
    mass_fraction_tolerance: float
    max_relative_overlap: float
    spec: DebrisSpec
    from_cache: bool
    generation_wall_s: float
    iterations: int
    cache_path: str = ""

    @property
    def masses_kg(self):
        return self.spec.density_kg_m3 * sphere_volume_m3(self.radii_m)


# ----------------------------------------------------------------------------- counts
def choose_counts(spec):
    """Sphere counts per size (tuple), see the module doc, step 1.

    Every size but the smallest takes floor or ceil of its real count w_k V_s / v_k; the
    smallest size then rounds the remaining volume to the nearest count. Only combinations
    whose remaining volume is at least v_min / 2 are admissible (so the smallest size gets at
    least one sphere and the total solid volume is within v_min / 2 of V_s = phi V_block);
    the all-floor one always is (solid_fraction >= phi_min). Of the admissible ones the one
    with the smallest worst mass-fraction error wins (ties: smaller total-volume error, then
    the first in itertools.product order)."""
    d = np.asarray(spec.diameters_m)
    w = np.asarray(spec.mass_fractions)
    v = sphere_volume_m3(d / 2.0)
    vs = spec.solid_fraction * spec.block_volume_m3
    ismall = int(np.argmin(d))
    others = [k for k in range(len(d)) if k != ismall]
    real = w * vs / v
    best = None
    for choice in itertools.product((0, 1), repeat=len(others)):
        n = np.zeros(len(d), dtype=np.int64)
        for k, c in zip(others, choice):
            n[k] = int(math.floor(real[k])) + c
        if np.any(n[others] < 1):
            continue
        rest = vs - float(np.dot(n, v))
        if rest < 0.5 * v[ismall]:
            continue
        n[ismall] = int(math.floor(rest / v[ismall] + 0.5))
        vol = float(np.dot(n, v))
        err = float(np.max(np.abs(n * v / vol - w)))
        key = (err, abs(vol - vs))
        if best is None or key < best[0]:
            best = (key, tuple(int(x) for x in n))
    if best is None:        # excluded by DebrisSpec (solid_fraction >= phi_min)
        raise ParameterError(f"solid_fraction={spec.solid_fraction!r}: too low to give every "
                             f"size a sphere, allowed range is "
                             f"[{spec.solid_fraction_range()[0]:g}, ...]")
    return best[1]


def phi_tolerance(spec):
    """|phi_achieved - phi| <= v_min / (2 V_block): the smallest size rounds the remaining
    volume to its nearest multiple of v_min (choose_counts)."""
    return sphere_volume_m3(min(spec.diameters_m) / 2.0) / (2.0 * spec.block_volume_m3)


def mass_fraction_tolerance(spec, counts=None):
    """Bound on |f_achieved_k - f_k| for every size k: sum_j v_j / V_a (V_a the achieved solid
    volume, v_j one sphere of size j).

    Proof, for any admissible combination of choose_counts (so also for the chosen one): for
    k other than the smallest size s, |n_k v_k - w_k V_s| < v_k (floor or ceil); the smallest
    rounds the rest, so |V_a - V_s| <= v_s / 2 and
    |n_s v_s - w_s V_s| <= v_s / 2 + sum_{k != s} v_k. Then for every k
    |n_k v_k / V_a - w_k| <= (|n_k v_k - w_k V_s| + w_k |V_s - V_a|) / V_a <= sum_j v_j / V_a.
    One size: 0."""
    if len(spec.diameters_m) == 1:
        return 0.0
    if counts is None:
        counts = choose_counts(spec)
    v = [sphere_volume_m3(di / 2.0) for di in spec.diameters_m]
    va = sum(n * vi for n, vi in zip(counts, v))
    return sum(v) / va


# ----------------------------------------------------------------------------- minimiser
class _Unreachable(Exception):
    """The iteration budget ran out; carries the positions reached."""
    def __init__(self, x):
        super().__init__("iteration budget exhausted")
        self.x = x


def _pairs(x, r_inf, skin):
    tree = cKDTree(x)
    p = tree.query_pairs(2.0 * float(r_inf.max()) + skin, output_type="ndarray")
    if len(p) == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    i, j = p[:, 0], p[:, 1]
    dist = np.linalg.norm(x[j] - x[i], axis=1)
    keep = dist < r_inf[i] + r_inf[j] + skin
    i, j = i[keep], j[keep]
    order = np.lexsort((j, i))          # deterministic, cache-friendly order
    return i[order].astype(np.intp), j[order].astype(np.intp)


def _relax(x, r, box, max_iter, inflation=INFLATION, log=None):
    """FIRE on the inflated harmonic energy until the true spheres are all separated.

    Returns (x, iterations). Raises _Unreachable if max_iter is exceeded."""
    n = len(r)
    r_inf = r * (1.0 + inflation)
    rmin = float(r.min())
    skin = 0.3 * rmin
    box = np.asarray(box, dtype=float)
    # FIRE parameters (Bitzek et al. 2006), unit mass and unit stiffness.
    dt_max, dt = DT_MAX, 0.05
    n_min, f_inc, f_dec, a_start, f_a = 5, 1.1, 0.5, 0.1, 0.99
    alpha, since_neg = a_start, 0
    v = np.zeros_like(x)
    i, j = _pairs(x, r_inf, skin)
    x_ref = x.copy()
    sum_r = r[i] + r[j]
    sum_ri = r_inf[i] + r_inf[j]
    for it in range(1, max_iter + 1):
        if np.max(np.abs(x - x_ref)) > 0.5 * skin / math.sqrt(3.0):
            i, j = _pairs(x, r_inf, skin)
            x_ref = x.copy()
            sum_r = r[i] + r[j]
            sum_ri = r_inf[i] + r_inf[j]
        dx = x[j] - x[i]
        dist = np.sqrt(np.einsum("ij,ij->i", dx, dx))
        # true separation and walls: the exit test
        true_ok = (dist.size == 0 or bool(np.all(dist >= sum_r)))
        if true_ok:
            lo_ok = np.all(x >= r[:, None])
            hi_ok = np.all(x <= box[None, :] - r[:, None])
            if lo_ok and hi_ok:
                return x, it - 1
        ov = sum_ri - dist
        m = ov > 0.0
        f = np.zeros_like(x)
        if np.any(m):
            im, jm = i[m], j[m]
            fp = dx[m] * (ov[m] / np.maximum(dist[m], 1e-300))[:, None]
            for c in range(3):
                f[:, c] += np.bincount(jm, weights=fp[:, c], minlength=n)
                f[:, c] -= np.bincount(im, weights=fp[:, c], minlength=n)
        f += np.maximum(r_inf[:, None] - x, 0.0)
        f -= np.maximum(x + r_inf[:, None] - box[None, :], 0.0)
        # FIRE step
        p = float(np.vdot(f, v))
        if p > 0.0:
            vn = math.sqrt(float(np.vdot(v, v)))
            fn = math.sqrt(float(np.vdot(f, f)))
            if fn > 0.0:
                v = (1.0 - alpha) * v + (alpha * vn / fn) * f
            since_neg += 1
            if since_neg > n_min:
                dt = min(dt * f_inc, dt_max)
                alpha *= f_a
        else:
            v[:] = 0.0
            dt *= f_dec
            alpha = a_start
            since_neg = 0
        v += f * dt
        x = x + v * dt
        if log is not None and it % 500 == 0:
            log(f"it {it} true max_ov/rmin {float(np.max(sum_r - dist, initial=0.0)) / rmin:.3e} dt {dt:.3g}")
    raise _Unreachable(x)


def check_packing(centres, radii, box):
    """(max relative pair overlap, max relative wall overlap), relative to the smaller radius
    of the pair (resp. the sphere's radius); <= 0 means no overlap. Full KD-tree search."""
    centres = np.asarray(centres, dtype=float)
    radii = np.asarray(radii, dtype=float)
    box = np.asarray(box, dtype=float)
    worst_pair = -np.inf
    if len(radii) > 1:
        tree = cKDTree(centres)
        p = tree.query_pairs(2.0 * float(radii.max()), output_type="ndarray")
        if len(p):
            i, j = p[:, 0], p[:, 1]
            dist = np.linalg.norm(centres[j] - centres[i], axis=1)
            rel = (radii[i] + radii[j] - dist) / np.minimum(radii[i], radii[j])
            worst_pair = float(rel.max())
    lo = (radii[:, None] - centres) / radii[:, None]
    hi = (centres + radii[:, None] - box[None, :]) / radii[:, None]
    worst_wall = float(max(lo.max(), hi.max()))
    return worst_pair, worst_wall


def max_iterations(n_spheres):
    """Iteration budget of the minimiser; beyond it the target is declared unreachable."""
    return 30000 + 2 * n_spheres


def _relax_draw(spec, r, box, draw, budget, log=None):
    """Random centres from the seed's draw-th stream (draw 0: the seed itself), relaxed with
    the inflation, then (near jamming) a second budget at the finer one. (x, iterations)."""
    rng = np.random.default_rng(spec.seed if draw == 0 else (spec.seed, draw))
    u = rng.random((len(r), 3))
    x = r[:, None] + u * (box[None, :] - 2.0 * r[:, None])
    try:
        return _relax(x, r, box, budget, log=log)
    except _Unreachable as stuck:
        x, iters = _relax(stuck.x, r, box, budget, inflation=FINE_INFLATION, log=log)
        return x, iters + budget


def _generate(spec, log=None):
    counts = choose_counts(spec)
    d = np.asarray(spec.diameters_m)
    species = np.repeat(np.arange(len(d)), counts)
    r = 0.5 * d[species]
    box = np.asarray(spec.block_m)
    budget = max_iterations(len(r))
    spent = 0
    for draw in range(MAX_DRAWS):   # near the bound some random starts jam below the target
        try:
            x, iters = _relax_draw(spec, r, box, draw, budget, log=log)
            break
        except _Unreachable:
            spent += 2 * budget
    else:
        lo, _ = spec.solid_fraction_range()
        raise ParameterError(
            f"solid_fraction={spec.solid_fraction!r}: not reached without overlap in the block "
            f"{spec.block_m!r} m by the minimiser ({MAX_DRAWS} random starts, {spent} "
            f"iterations); the block's reachable range is [{lo:g}, "
            f"{estimated_max_solid_fraction(spec):.4f}]: use a lower value or a larger block") from None
    pair, wall = check_packing(x, r, box)
    if pair > 0.0 or wall > 0.0:
        raise RuntimeError(f"packing check failed: pair overlap {pair}, wall {wall}")
    return x, r, species, counts, spent + iters


# ----------------------------------------------------------------------------- cache
def cache_key(spec):
    payload = {
        "method": METHOD_VERSION,
        "inflation": INFLATION,
        "diameters_m": [repr(float(v)) for v in spec.diameters_m],
        "mass_fractions": [repr(float(v)) for v in spec.mass_fractions],
        "solid_fraction": repr(float(spec.solid_fraction)),
        "block_m": [repr(float(v)) for v in spec.block_m],
        "seed": int(spec.seed),
    }
    text = json.dumps(payload, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def cache_dir():
    return os.environ.get(CACHE_ENV) or DEFAULT_CACHE_DIR


def _load(path, key):
    try:
        with np.load(path, allow_pickle=False) as z:
            if str(z["key"]) != key:
                return None
            return (z["centres_m"].copy(), z["radii_m"].copy(), z["species"].copy(),
                    tuple(int(c) for c in z["counts"]), float(z["generation_wall_s"]),
                    int(z["iterations"]))
    except (OSError, KeyError, ValueError):
        return None


def _save(path, key, x, r, species, counts, wall_s, iters):
    folder = os.path.dirname(path)
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, key=np.array(key), centres_m=x, radii_m=r, species=species,
                     counts=np.array(counts, dtype=np.int64),
                     generation_wall_s=np.array(wall_s), iterations=np.array(iters))
        os.replace(tmp, path)
    except OSError as exc:
        warnings.warn(f"packing cache not written ({path}): {exc}")


# ----------------------------------------------------------------------------- API
def make_packing(spec, use_cache=True, cache_folder=None, log=None):
    """The packing for ``spec`` (a DebrisSpec), from the cache when there.

    cache_folder overrides DEBRISFLOW_PACKING_CACHE / the default folder. Raises
    ParameterError (naming solid_fraction) when the target cannot be reached. Does not use
    YADE (safe to call with a scene set up)."""
    if not isinstance(spec, DebrisSpec):
        raise ParameterError(f"spec={spec!r}: must be a DebrisSpec")
    key = cache_key(spec)
    path = os.path.join(cache_folder or cache_dir(), f"packing-{key[:32]}.npz")
    hit = _load(path, key) if use_cache and os.path.exists(path) else None
    if hit is not None:
        x, r, species, counts, wall_s, iters = hit
        from_cache = True
    else:
        t0 = time.perf_counter()
        x, r, species, counts, iters = _generate(spec, log=log)
        wall_s = time.perf_counter() - t0
        from_cache = False
        if use_cache:
            _save(path, key, x, r, species, counts, wall_s, iters)
    for a in (x, r, species):
        a.setflags(write=False)
    v = sphere_volume_m3(r)
    vs = float(v.sum())
    fractions = tuple(float(v[species == k].sum() / vs) for k in range(len(spec.diameters_m)))
    pair, wall = check_packing(x, r, spec.block_m) if from_cache else (None, None)
    if from_cache and (pair > 0.0 or wall > 0.0):
        raise RuntimeError(f"cached packing {path} overlaps: pair {pair}, wall {wall}")
    return Packing(
        centres_m=x, radii_m=r, species=species, counts=counts,
        achieved_solid_fraction=vs / spec.block_volume_m3,
        achieved_mass_fractions=fractions,
        phi_tolerance=phi_tolerance(spec),
        mass_fraction_tolerance=mass_fraction_tolerance(spec, counts),
        max_relative_overlap=0.0, spec=spec, from_cache=from_cache,
        generation_wall_s=wall_s, iterations=iters,
        cache_path=path if use_cache else "")
