"""Tier 1: a fixed packed bed with water driven through it, through the coupling's exchange
(a real packing from sim.packing, divided porosity, Koch-Hill): the bed's pressure drop per
length, which in steady uniform flow is the drag per unit volume, against Ergun's equation
    dp/dx = 150 mu (1 - e)^2 U / (e^3 d^2) + 1.75 rho (1 - e) U^2 / (e^3 d)
over superficial velocities U from creeping flow to Re ~ 1000.

Koch-Hill and Ergun are two fits that disagree by themselves: at the bed's porosity the test
computes that disagreement from the formulae alone (dp_KH = beta(eps_p, Re) U / eps_f), and
requires the measured deviation from Ergun to stay within it plus the packing's own spread
(the cells' solid fractions differ: the bound adds the KH drop's range over the cells)."""
import numpy as np
import pytest

from coupling.drag import koch_hill
from coupling.exchange import compute_exchange
from coupling.mapping import BoxMesh
from fluid.spec import FluidSpec
from sim.packing import DebrisSpec, make_packing

D = 0.02
RHO, MU = 1000.0, 1e-3
CELL = 0.06
BLOCK = 0.36


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    spec = DebrisSpec(diameters_m=(D,), mass_fractions=(1.0,), solid_fraction=0.5,
                      block_m=(BLOCK, BLOCK, BLOCK), seed=1)
    return make_packing(spec, cache_folder=str(tmp_path_factory.mktemp("packings")))


def ergun(eps_f, u_sup):
    return (150 * MU * (1 - eps_f) ** 2 * u_sup / (eps_f**3 * D**2)
            + 1.75 * RHO * (1 - eps_f) * u_sup**2 / (eps_f**3 * D))


def koch_hill_drop(eps_f, u_sup):
    u = u_sup / eps_f
    re = eps_f * RHO * D * u / MU
    return koch_hill(1 - eps_f, re, MU, D) * u


@pytest.mark.parametrize("u_sup", [1e-4, 1e-3, 1e-2, 5e-2])
def test_bed_pressure_drop_against_ergun(bed, u_sup):
    n = int(round(BLOCK / CELL))
    mesh = BoxMesh((BLOCK, BLOCK, BLOCK), (n, n, n))
    cells = mesh.n_cells
    # interior cells: one cell away from the block's faces, where the walls loosen the packing
    ijk = np.array(np.unravel_index(np.arange(cells), (n, n, n), order="F")).T
    interior = np.all((ijk > 0) & (ijk < n - 1), axis=1)
    first = compute_exchange(mesh, bed.centres_m, np.zeros_like(bed.centres_m), bed.radii_m,
                             np.zeros((cells, 3)), np.ones(cells), gravity_m_s2=(0, 0, 0),
                             fluid=FluidSpec(), drag="koch_hill", porosity="divided")
    eps_f = first.eps_f
    u_f = np.zeros((cells, 3))
    u_f[:, 0] = u_sup / eps_f            # interstitial velocity of a uniform superficial flow
    ex = compute_exchange(mesh, bed.centres_m, np.zeros_like(bed.centres_m), bed.radii_m, u_f,
                          np.ones(cells), gravity_m_s2=(0, 0, 0), fluid=FluidSpec(),
                          drag="koch_hill", porosity="divided")
    drag_on_fluid = -ex.drag_on_fluid_N()[:, 0]            # per cell, N
    dp_dx = drag_on_fluid[interior].sum() / (interior.sum() * mesh.cell_volume_m3)
    e_bed = float(np.mean(eps_f[interior]))
    reference = ergun(e_bed, u_sup)
    correlations_disagree = abs(koch_hill_drop(e_bed, u_sup) / reference - 1)
    per_cell = np.array([koch_hill_drop(e, u_sup) for e in eps_f[interior]])
    spread = (per_cell.max() - per_cell.min()) / reference
    deviation = abs(dp_dx / reference - 1)
    assert 0.4 < e_bed < 0.6
    assert deviation <= correlations_disagree + spread, (deviation, correlations_disagree, spread)
