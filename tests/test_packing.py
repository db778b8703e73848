"""Debris packing generator (sim/packing.py): solid fraction, mass fractions, overlaps,
containment, reproducibility, cache and parameter validation.

Tolerances come from the geometry: the solid volume is a sum of whole spheres, so phi can
only be matched to half a small sphere's volume over the block volume, and the mass fractions
to one sphere of each size over the solid volume (see choose_counts); the overlap bound the
module states is zero."""
import math
import os

import numpy as np
import pytest
from scipy.spatial import cKDTree

import sim.packing as packing
from base.debris import DebrisSpec
from base.validate import ParameterError
from sim.packing import make_packing

SMALL = (0.4, 0.35, 0.4)
MEDIUM = (0.8, 0.7, 0.8)
DEFAULT = (1.2, 1.05, 1.2)


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv(packing.CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def sphere_volume(d):
    return math.pi * d ** 3 / 6.0


def assert_no_overlap_and_inside(p):
    x, r = np.asarray(p.centres_m), np.asarray(p.radii_m)
    L = np.asarray(p.spec.block_m)
    assert x.shape == (len(r), 3)
    # inside the block: every face, exactly (stated bound zero)
    assert np.all(x - r[:, None] >= 0.0)
    assert np.all(x + r[:, None] <= L[None, :])
    # pairwise, every pair closer than the sum of the two largest radii
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * r.max(), output_type="ndarray")
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        dist = np.linalg.norm(x[i] - x[j], axis=1)
        gap = dist - (r[i] + r[j])
        assert gap.min() >= 0.0, f"overlap {-gap.min() / r.min():.3e} of the smaller radius"
    # and a brute-force check on a subset that does not rely on the KD-tree
    sub = slice(0, min(len(r), 400))
    d = np.linalg.norm(x[sub, None, :] - x[None, sub, :], axis=2)
    s = r[sub, None] + r[None, sub]
    np.fill_diagonal(d, np.inf)
    assert np.all(d >= s)


def check_fractions(p):
    spec = p.spec
    V = spec.block_volume_m3
    r = np.asarray(p.radii_m)
    vol = 4.0 / 3.0 * math.pi * r ** 3
    phi = vol.sum() / V
    assert p.achieved_solid_fraction == pytest.approx(phi, rel=1e-12)
    phi_tol = sphere_volume(min(spec.diameters_m)) / (2.0 * V)
    assert abs(phi - spec.solid_fraction) <= phi_tol * (1 + 1e-9)
    # radii are exactly the requested sizes
    sizes = sorted(set(np.round(2.0 * r, 12)))
    assert sizes == sorted(spec.diameters_m)
    mf_tol = (sum(sphere_volume(d) for d in spec.diameters_m) / vol.sum()
              if len(spec.diameters_m) > 1 else 0.0)
    for k, (d, w) in enumerate(zip(spec.diameters_m, spec.mass_fractions)):
        got = vol[np.isclose(2.0 * r, d)].sum() / vol.sum()
        assert p.achieved_mass_fractions[k] == pytest.approx(got, rel=1e-12)
        assert abs(got - w) <= mf_tol
        assert p.counts[k] == int(np.isclose(2.0 * r, d).sum()) >= 1
    # the big size takes floor or ceil of its real count
    vs = spec.solid_fraction * V
    kb = int(np.argmax(spec.diameters_m))
    real = spec.mass_fractions[kb] * vs / sphere_volume(spec.diameters_m[kb])
    assert p.counts[kb] in (math.floor(real), math.ceil(real))
    assert p.phi_tolerance == pytest.approx(phi_tol)
    assert p.mass_fraction_tolerance == pytest.approx(mf_tol)


@pytest.mark.parametrize("phi,block", [(0.0739, SMALL), (0.3370, SMALL), (0.5508, SMALL),
                                       (0.6041, MEDIUM), (0.0739, DEFAULT),
                                       (0.4983, DEFAULT), (0.6041, DEFAULT)])
def test_packing_reaches_phi_without_overlap(phi, block):
    spec = DebrisSpec(solid_fraction=phi, block_m=block, seed=3)
    p = make_packing(spec)
    assert not p.from_cache
    assert p.spec == spec
    assert p.max_relative_overlap == 0.0
    check_fractions(p)
    assert_no_overlap_and_inside(p)


def test_group2_densest_row_packs_in_the_study_block():
    # the study preset's block and seed 0 at the paper's densest solid fraction: a seed that
    # needs ~29,000 iterations (seeds 1 and 2 need ~10,000)
    spec = DebrisSpec(solid_fraction=0.6041, block_m=(0.6, 0.525, 0.6), seed=0)
    p = make_packing(spec, use_cache=False)
    check_fractions(p)
    assert_no_overlap_and_inside(p)


def test_default_mixture_counts_for_the_default_block():
    # 0.6041 * 1.512 m^3 = 0.9134 m^3 solid: 80 % in 0.08 m spheres (2.68e-4 m^3 each)
    spec = DebrisSpec(solid_fraction=0.6041)
    n = packing.choose_counts(spec)
    assert n[1] in (2725, 2726)
    assert abs(n[0] - 0.2 * 0.6041 * 1.512 / sphere_volume(0.04)) < 3


def test_other_size_lists():
    spec = DebrisSpec(diameters_m=[0.03, 0.05, 0.1], mass_fractions=[0.3, 0.3, 0.4],
                      solid_fraction=0.3, block_m=(0.5, 0.5, 0.5), seed=1)
    assert spec.diameters_m == (0.03, 0.05, 0.1)
    p = make_packing(spec)
    check_fractions(p)
    assert_no_overlap_and_inside(p)
    mono = DebrisSpec(diameters_m=(0.05,), mass_fractions=(1.0,), solid_fraction=0.4,
                      block_m=SMALL, seed=1)
    pm = make_packing(mono)
    check_fractions(pm)
    assert_no_overlap_and_inside(pm)
    assert pm.mass_fraction_tolerance == 0.0


def test_reproducible_from_seed_and_different_for_another():
    spec = DebrisSpec(solid_fraction=0.4983, block_m=SMALL, seed=11)
    a = make_packing(spec, use_cache=False)
    b = make_packing(spec, use_cache=False)
    assert not a.from_cache and not b.from_cache
    assert a.centres_m.tobytes() == b.centres_m.tobytes()
    assert a.radii_m.tobytes() == b.radii_m.tobytes()
    c = make_packing(DebrisSpec(solid_fraction=0.4983, block_m=SMALL, seed=12), use_cache=False)
    assert c.counts == a.counts
    assert not np.allclose(a.centres_m, c.centres_m)


def test_cache_hit_returns_identical_packing(_cache):
    spec = DebrisSpec(solid_fraction=0.3370, block_m=SMALL, seed=5)
    a = make_packing(spec)
    assert not a.from_cache
    assert os.path.dirname(a.cache_path) == str(_cache)
    assert os.path.exists(a.cache_path)
    b = make_packing(spec)
    assert b.from_cache
    assert np.array_equal(a.centres_m, b.centres_m) and np.array_equal(a.radii_m, b.radii_m)
    assert a.centres_m.tobytes() == b.centres_m.tobytes()
    assert b.achieved_solid_fraction == a.achieved_solid_fraction
    assert b.achieved_mass_fractions == a.achieved_mass_fractions
    assert b.generation_wall_s == a.generation_wall_s
    # explicit folder wins over the environment
    other = _cache.parent / "other"
    c = make_packing(spec, cache_folder=str(other))
    assert not c.from_cache and os.path.dirname(c.cache_path) == str(other)
    # a corrupt file is regenerated, not trusted
    with open(a.cache_path, "wb") as fh:
        fh.write(b"not an npz")
    d = make_packing(spec)
    assert not d.from_cache and d.centres_m.tobytes() == a.centres_m.tobytes()


def test_cache_key_depends_on_every_geometric_parameter():
    base = DebrisSpec(solid_fraction=0.3, block_m=SMALL, seed=1)
    keys = {packing.cache_key(base)}
    variants = [dict(seed=2), dict(solid_fraction=0.31), dict(block_m=(0.4, 0.35, 0.41)),
                dict(diameters_m=(0.04, 0.081)), dict(mass_fractions=(0.25, 0.75))]
    for v in variants:
        fields = dict(diameters_m=base.diameters_m, mass_fractions=base.mass_fractions,
                      solid_fraction=base.solid_fraction, block_m=base.block_m, seed=base.seed)
        fields.update(v)
        keys.add(packing.cache_key(DebrisSpec(**fields)))
    assert len(keys) == len(variants) + 1
    same = DebrisSpec(solid_fraction=0.3, block_m=list(SMALL), seed=1, density_kg_m3=2600)
    assert packing.cache_key(same) == packing.cache_key(base)


@pytest.mark.parametrize("phi,block", [(0.75, DEFAULT), (0.64, DEFAULT), (0.6041, SMALL)])
def test_unreachable_phi_is_a_parameter_error(phi, block):
    with pytest.raises(ParameterError) as exc:
        DebrisSpec(solid_fraction=phi, block_m=block)
    msg = str(exc.value)
    assert "solid_fraction" in msg and repr(phi) in msg and "range" in msg


def test_minimiser_giving_up_is_a_parameter_error(monkeypatch):
    monkeypatch.setattr(packing, "max_iterations", lambda n: 50)
    spec = DebrisSpec(solid_fraction=0.55, block_m=SMALL, seed=1)
    with pytest.raises(ParameterError) as exc:
        make_packing(spec, use_cache=False)
    assert "solid_fraction=0.55" in str(exc.value) and "range" in str(exc.value)


@pytest.mark.parametrize("kwargs,name", [
    (dict(diameters_m=(-0.04, 0.08)), "diameters_m[0]"),
    (dict(diameters_m=(0.04, 0.0)), "diameters_m[1]"),
    (dict(diameters_m=(0.04, 0.04)), "diameters_m"),
    (dict(mass_fractions=(0.3, 0.8)), "mass_fractions"),
    (dict(mass_fractions=(0.2, 0.8, 0.0)), "mass_fractions"),
    (dict(diameters_m=(0.04, 0.08, 0.1)), "mass_fractions"),
    (dict(mass_fractions=(1.2, -0.2)), "mass_fractions[0]"),
    (dict(solid_fraction=0.0), "solid_fraction"),
    (dict(solid_fraction=-0.1), "solid_fraction"),
    (dict(solid_fraction=float("nan")), "solid_fraction"),
    (dict(solid_fraction=1e-4), "solid_fraction"),
    (dict(block_m=(1.2, 1.05)), "block_m"),
    (dict(block_m=(1.2, -1.0, 1.2)), "block_m.height_m"),
    (dict(block_m=(1.2, 0.07, 1.2)), "block_m.height_m"),
    (dict(seed=-1), "seed"),
    (dict(seed=1.5), "seed"),
    (dict(density_kg_m3=0.0), "density_kg_m3"),
    (dict(diameters_m="0.04"), "diameters_m"),
])
def test_bad_inputs_are_parameter_errors(kwargs, name):
    with pytest.raises(ParameterError) as exc:
        DebrisSpec(**kwargs)
    assert str(exc.value).startswith(name + "=")


def test_defaults_are_table_1_and_spec_is_frozen():
    s = DebrisSpec()
    assert s.diameters_m == (0.04, 0.08) and s.mass_fractions == (0.2, 0.8)
    assert s.block_m == (1.2, 1.05, 1.2) and s.density_kg_m3 == 2500.0
    with pytest.raises(Exception):
        s.seed = 3
    assert hash(s) == hash(DebrisSpec())
    lo, hi = s.solid_fraction_range()
    assert lo < 0.0739 and hi >= 0.6041


def test_packing_arrays_are_read_only_and_masses():
    p = make_packing(DebrisSpec(solid_fraction=0.1478, block_m=SMALL, seed=2))
    with pytest.raises(ValueError):
        p.centres_m[0, 0] = 1.0
    m = p.masses_kg
    assert m.sum() == pytest.approx(2500.0 * p.achieved_solid_fraction * p.spec.block_volume_m3)


def test_a_target_above_the_bound_is_refused_before_packing(monkeypatch):
    """Issue 16: 0.62 of 2 mm grains in a 4 cm cube passed the old check (estimate 0.642 plus
    a 0.02 margin) and failed after 40 minutes of minimisation; the bound refuses it at once."""
    monkeypatch.setattr(packing, "_relax", lambda *a, **k: pytest.fail("packing started"))
    with pytest.raises(ParameterError, match="solid_fraction=0.62"):
        DebrisSpec(diameters_m=(0.002,), mass_fractions=(1.0,), solid_fraction=0.62,
                   block_m=(0.04, 0.04, 0.04))
    for block in (DEFAULT, (0.6, 0.525, 0.6)):       # the paper's densest, at both scales
        assert DebrisSpec(solid_fraction=0.6041, block_m=block).solid_fraction_range()[1] >= 0.6041


@pytest.mark.parametrize("diameters_m,mass_fractions,block_m,seed", [
    ((0.04, 0.08), (0.2, 0.8), SMALL, 0), ((0.04, 0.08), (0.2, 0.8), SMALL, 1),
    ((0.04,), (1.0,), (0.3, 0.3, 0.3), 1), ((0.02, 0.08), (0.2, 0.8), SMALL, 0)])
def test_the_packer_meets_its_bound(diameters_m, mass_fractions, block_m, seed, tmp_path):
    """At exactly estimated_max_solid_fraction, for the paper's 1:2 mixture, one size and a
    1:4 mixture, in blocks a few big grains wide (where the walls and the start matter most)."""
    from base.debris import estimated_max_solid_fraction
    probe = DebrisSpec(diameters_m=diameters_m, mass_fractions=mass_fractions, block_m=block_m,
                       solid_fraction=0.3)
    phi = estimated_max_solid_fraction(probe)
    spec = DebrisSpec(diameters_m=diameters_m, mass_fractions=mass_fractions, block_m=block_m,
                      solid_fraction=phi, seed=seed)
    p = make_packing(spec, use_cache=False)
    assert abs(p.achieved_solid_fraction - phi) <= p.phi_tolerance
    pair, wall = packing.check_packing(p.centres_m, p.radii_m, block_m)
    assert pair <= 0.0 and wall <= 0.0
