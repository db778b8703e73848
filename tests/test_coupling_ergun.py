"""Tier 1: a fixed bed with water driven through it, through the coupling's public exchange
(compute_exchange, default drag and porosity): in steady uniform flow the bed's pressure drop
per length is the drag the fluid feels per unit volume, -sum Ksl (U - Us) V / V_bed.

The references are written here from their own formulae, never from the drag function:
    Ergun          dp/dx = 150 mu eps_p^2 U / (eps_f^3 d^2) + 1.75 rho eps_p U^2 / (eps_f^3 d)
    Carman-Kozeny  dp/dx = 180 mu eps_p^2 U / (eps_f^3 d^2)
    Koch-Hill      dp/dx = n F_particle = 18 mu eps_p U F / d^2, F = F0 + F3 Re / 2
(U superficial; Koch & Hill's F is the whole force on a particle over Stokes' at U). In a dense
bed (eps_p >= 0.4) Koch-Hill's F0 = 10 eps_p / eps_f^3 is Carman-Kozeny, 1.2 x Ergun in creeping
flow; at high Re the ratio tends to that of the inertial terms, 9 F3 eps_f^3 / 1.75, so Koch-Hill
lies between the two ratios at every Re. The paper's literal Eq. 9 (model A in this model-B
solver) gives eps_f x these drops: 0.48 x Ergun at eps_f = 0.4, which these tests refuse.

Beds: a simple cubic lattice of spacing a (eps_p = pi d^3 / (6 a^3), overlapping spheres for the
densest) on cells of 2a: for each of the divided porosity's sample offsets the spheres' points
form a lattice of period a, so every cell holds exactly 8 spheres' volume; and a random packing
from sim.packing (eps_p about 0.5), where the cells' solid fractions differ."""
import math

import numpy as np
import pytest

from base.debris import DebrisSpec
from base.fluid import FluidSpec
from coupling.exchange import compute_exchange
from coupling.mapping import BoxMesh
from sim.packing import make_packing

pytestmark = pytest.mark.xdist_group("test_coupling_ergun")   # module fixtures: one worker runs the file

D = 0.02
RHO, MU = 1000.0, 1e-3
POROSITIES = (0.36, 0.4, 0.45, 0.5, 0.6)
REYNOLDS = (1e-3, 1.0, 10.0, 100.0, 1000.0)      # Re_p = rho d U / mu


def ergun(eps_f, u):
    return (150 * MU * (1 - eps_f) ** 2 * u / (eps_f ** 3 * D ** 2)
            + 1.75 * RHO * (1 - eps_f) * u ** 2 / (eps_f ** 3 * D))


def carman_kozeny(eps_f, u):
    return 180 * MU * (1 - eps_f) ** 2 * u / (eps_f ** 3 * D ** 2)


def koch_hill_f3(eps_f):
    return 0.0673 + 0.212 * (1 - eps_f) + 0.0232 / eps_f ** 5


def koch_hill_dense(eps_f, u):
    """Koch & Hill's bed for eps_p >= 0.4 (F0 = 10 eps_p / eps_f^3)."""
    eps_p = 1 - eps_f
    re = RHO * D * u / MU
    f = 10 * eps_p / eps_f ** 3 + 0.5 * koch_hill_f3(eps_f) * re
    return 18 * MU * eps_p * u * f / D ** 2


def pressure_drop(centres, radii, mesh, interior, u_sup, **smoothing):
    """-sum of the drag on the fluid over the interior cells per their volume, for the
    interstitial velocity U / eps_f of a uniform superficial flow U along x."""
    cells = mesh.n_cells
    still = np.zeros_like(centres)
    first = compute_exchange(mesh, centres, still, radii, np.zeros((cells, 3)), np.ones(cells),
                             gravity_m_s2=(0, 0, 0), fluid=FluidSpec(), **smoothing)
    u_f = np.zeros((cells, 3))
    u_f[:, 0] = u_sup / first.eps_f
    ex = compute_exchange(mesh, centres, still, radii, u_f, np.ones(cells),
                          gravity_m_s2=(0, 0, 0), fluid=FluidSpec(), **smoothing)
    drag_on_fluid = -ex.drag_on_fluid_N()[:, 0]
    return drag_on_fluid[interior].sum() / (interior.sum() * mesh.cell_volume_m3), first.eps_f


def interior_cells(n):
    ijk = np.array(np.unravel_index(np.arange(n ** 3), (n, n, n), order="F")).T
    return np.all((ijk > 0) & (ijk < n - 1), axis=1)


def lattice_bed(eps_f):
    a = D * (math.pi / (6 * (1 - eps_f))) ** (1 / 3)
    per_axis = 8
    g = (np.arange(per_axis) + 0.5) * a
    centres = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    mesh = BoxMesh((per_axis * a,) * 3, (4, 4, 4))
    return centres, np.full(len(centres), D / 2), mesh, interior_cells(4)


@pytest.mark.parametrize("eps_f", POROSITIES)
def test_lattice_bed_drop_is_koch_hill_between_carman_kozeny_and_ergun(eps_f):
    centres, radii, mesh, interior = lattice_bed(eps_f)
    for re in REYNOLDS:
        u = re * MU / (RHO * D)
        dp, eps_cells = pressure_drop(centres, radii, mesh, interior, u)
        assert eps_cells[interior] == pytest.approx(eps_f, rel=1e-9)
        assert dp == pytest.approx(koch_hill_dense(eps_f, u), rel=1e-9), re
        ratio = dp / ergun(eps_f, u)
        print(f"eps_f {eps_f:g} Re {re:g}: exchange / Ergun {ratio:.3f}")
        inertial = 9 * koch_hill_f3(eps_f) * eps_f ** 3 / 1.75
        lo, hi = min(1.2, inertial), max(1.2, inertial)
        assert lo * (1 - 1e-9) <= ratio <= hi * (1 + 1e-9), (re, ratio, lo, hi)
        if re <= 1e-3:          # creeping: Carman-Kozeny, 1.2 x Ergun (F3 Re / 2 adds < 1e-4)
            assert dp == pytest.approx(carman_kozeny(eps_f, u), rel=1e-4)
            assert 1.0 <= ratio <= 1.45


@pytest.fixture(scope="module")
def packed_bed(tmp_path_factory):
    block = 0.36
    spec = DebrisSpec(diameters_m=(D,), mass_fractions=(1.0,), solid_fraction=0.5,
                      block_m=(block, block, block), seed=1)
    bed = make_packing(spec, cache_folder=str(tmp_path_factory.mktemp("packings")))
    n = 6                                       # 0.06 m cells: 3 grains across
    return bed, BoxMesh((block, block, block), (n, n, n)), interior_cells(n)


@pytest.mark.parametrize("u_sup", [1e-7, 1e-3, 5e-2])
def test_random_packing_drop_against_ergun(packed_bed, u_sup):
    """One cell away from the block's faces (the walls loosen the packing): the bed's drop lies
    within the range of Koch-Hill's drops at the cells' porosities (each grain sees a mean of
    the cells it overlaps), and in creeping flow within 1.0-1.45 x Ergun at the mean porosity."""
    bed, mesh, interior = packed_bed
    dp, eps_cells = pressure_drop(bed.centres_m, bed.radii_m, mesh, interior, u_sup)
    e_cells = eps_cells[interior]
    e_bed = float(np.mean(e_cells))
    assert 0.4 < e_bed < 0.6 and np.all(1 - e_cells >= 0.4)
    per_cell = np.array([koch_hill_dense(e, u_sup) for e in e_cells])
    assert per_cell.min() * (1 - 1e-9) <= dp <= per_cell.max() * (1 + 1e-9)
    print(f"packing eps_f {e_bed:.3f} U {u_sup:g} m/s: "
          f"exchange / Ergun {dp / ergun(e_bed, u_sup):.3f}")
    if u_sup <= 1e-7:
        assert 1.0 <= dp / ergun(e_bed, u_sup) <= 1.45


@pytest.mark.parametrize("u_sup", [1e-7, 5e-2])
def test_smoothing_keeps_the_random_beds_drop(packed_bed, u_sup):
    """The same bed with the fields smoothed over a cell (issue 16): the drop over the whole
    block in the same superficial flow is the unsmoothed one, though the fluid's eps_f and Ksl
    per cell have moved."""
    bed, mesh, _ = packed_bed
    every = np.ones(mesh.n_cells, bool)
    dp_raw, eps_raw = pressure_drop(bed.centres_m, bed.radii_m, mesh, every, u_sup)
    dp_s, eps_s = pressure_drop(bed.centres_m, bed.radii_m, mesh, every, u_sup,
                                smoothing="implicit_diffusion", smoothing_length_m=0.06)
    assert np.abs(eps_s - eps_raw).max() > 0.02
    assert dp_s == pytest.approx(dp_raw, rel=1e-9)
