"""The smoothing family (coupling/smoothing.py) against a sparse solve of its defining equation,
written out here: (I - L^2 lap_h) phi* = phi, lap_h the 7-point Laplacian of the box with zero
flux through its faces; conservation, bounds, the spread of a point source (variance 2 L^2 on
a line, from the operator's symbol) and the exchange's totals with smoothing on."""
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from base.families import SMOOTHING_MODELS
from base.scene import Coupling
from base.validate import ParameterError
from coupling import BoxMesh, compute_exchange, particle_volumes_m3
from coupling.smoothing import smoother


def neumann_laplacian(mesh):
    """-lap_h as a sparse matrix in solver order (id = i + nx (j + ny k)), zero-flux faces:
    each face between two cells couples them with 1/dx^2; a boundary face adds nothing."""
    nx, ny, nz = mesh.n_cells_xyz
    n = mesh.n_cells
    ids = np.arange(n).reshape(nz, ny, nx)
    rows, cols, vals = [], [], []
    for axis, h in zip((2, 1, 0), mesh.cell_size_m):   # ids' axes are (k, j, i)
        a = np.take(ids, range(ids.shape[axis] - 1), axis=axis).ravel()
        b = np.take(ids, range(1, ids.shape[axis]), axis=axis).ravel()
        w = 1.0 / h ** 2
        rows += [a, b, a, b]
        cols += [b, a, a, b]
        vals += [np.full(a.size, -w), np.full(a.size, -w), np.full(a.size, w), np.full(a.size, w)]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


MESH = BoxMesh((1.2, 0.5, 0.7), (12, 4, 5))   # unequal cell sizes per axis: 0.1, 0.125, 0.14 m


@pytest.mark.parametrize("length_m", [0.05, 0.15, 0.4])
def test_implicit_diffusion_solves_its_equation(length_m):
    rng = np.random.default_rng(3)
    phi = rng.uniform(0.3, 1.0, MESH.n_cells)
    vec = rng.normal(size=(MESH.n_cells, 3))
    a = sp.identity(MESH.n_cells) + length_m ** 2 * neumann_laplacian(MESH)
    smooth = smoother("implicit_diffusion", MESH, length_m)
    got = smooth(phi)
    np.testing.assert_allclose(got, spsolve(a.tocsc(), phi), rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(smooth(vec), np.column_stack([spsolve(a.tocsc(), vec[:, c]) for c in range(3)]),
                               rtol=1e-11, atol=1e-12)
    assert got.sum() == pytest.approx(phi.sum(), rel=1e-13)              # the integral kept
    assert phi.min() - 1e-14 <= got.min() and got.max() <= phi.max() + 1e-14   # bounds kept
    assert np.ptp(got) < np.ptp(phi)


def test_a_point_source_spreads_with_variance_two_length_squared():
    """On a long line of cells a unit source spreads with variance 2 L^2 (the symbol
    1 / (1 + L^2 k^2 + ...) of the operator); a wrong length scale fails by its square."""
    dx, n, length_m = 0.01, 2001, 0.05
    mesh = BoxMesh((dx * n, dx, dx), (n, 1, 1))
    phi = np.zeros(n)
    phi[n // 2] = 1.0
    got = smoother("implicit_diffusion", mesh, length_m)(phi)
    x = (np.arange(n) - n // 2) * dx
    assert got.sum() == pytest.approx(1.0, rel=1e-12)
    assert np.sum(got * x ** 2) == pytest.approx(2 * length_m ** 2, rel=1e-6)


def test_none_is_the_identity_and_names_are_checked():
    phi = np.random.default_rng(1).uniform(size=MESH.n_cells)
    assert np.array_equal(smoother("none", MESH, 0.0)(phi), phi)
    assert sorted(SMOOTHING_MODELS) == ["implicit_diffusion", "none"]
    with pytest.raises(ParameterError, match=r"smoothing model='gaussian'.*\['implicit_diffusion', 'none'\]"):
        smoother("gaussian", MESH, 0.1)
    with pytest.raises(ParameterError, match="needs a length > 0"):
        smoother("implicit_diffusion", MESH, 0.0)
    Coupling(smoothing="implicit_diffusion", smoothing_length_m=0.15)
    for bad in (dict(smoothing="implicit_diffusion"), dict(smoothing_length_m=0.1),
                dict(smoothing="implicit_diffusion", smoothing_length_m=-0.1)):
        with pytest.raises(ParameterError, match="smoothing"):
            Coupling(**bad)


def test_exchange_with_smoothing_keeps_the_totals():
    """Smoothed eps_f stays in [eps_f_min, 1] and keeps the solid volume; the particles keep their
    unsmoothed eps_f; the fluid's drag is exactly minus the particles' for any fluid velocity;
    in a uniform superficial flow every particle feels its unsmoothed drag (a bed's resistance
    kept) although Ksl V itself is moved."""
    mesh = BoxMesh((1.0, 1.0, 1.0), (5, 5, 5))
    rng = np.random.default_rng(5)
    n = 300
    p = rng.uniform(0.05, 0.95, (n, 3))
    r = rng.uniform(0.01, 0.06, n)
    v = rng.normal(size=(n, 3))
    a = np.ones(mesh.n_cells)
    kw = dict(gravity_m_s2=(0.0, -9.81, 0.0), porosity="divided")
    smooth_kw = dict(smoothing="implicit_diffusion", smoothing_length_m=0.3)
    u_any = rng.normal(size=(mesh.n_cells, 3))
    raw = compute_exchange(mesh, p, v, r, u_any, a, **kw)
    sm = compute_exchange(mesh, p, v, r, u_any, a, **smooth_kw, **kw)
    vol = mesh.cell_volume_m3
    assert np.sum(1 - sm.eps_f) * vol == pytest.approx(np.sum(1 - raw.eps_f) * vol, rel=1e-12)
    assert sm.eps_f.min() >= raw.eps_f.min() - 1e-14 and sm.eps_f.max() <= 1.0 + 1e-14
    assert np.ptp(sm.eps_f) < np.ptp(raw.eps_f)
    np.testing.assert_array_equal(sm.eps_p, raw.eps_p)
    np.testing.assert_array_equal(sm.eps_f_particles, raw.eps_f)
    c = particle_volumes_m3(r) * sm.k_drag_kg_m3_s * sm.inside     # each particle's N s/m
    np.testing.assert_allclose((sm.k_sl_kg_m3_s[:, None] * sm.u_s_m_s).sum(axis=0) * vol,
                               (c[:, None] * v).sum(axis=0), rtol=1e-11)
    scale = np.abs(sm.drag_N).sum()
    assert np.abs(sm.drag_N.sum(axis=0) + sm.drag_on_fluid_N().sum(axis=0)).max() <= 1e-11 * scale
    assert not np.allclose(sm.drag_N, raw.drag_N)

    q = np.array([0.4, -0.2, 0.1])                       # superficial velocity, uniform
    plug_raw = compute_exchange(mesh, p, v, r, q / raw.eps_f[:, None], a, **kw)
    plug_sm = compute_exchange(mesh, p, v, r, q / sm.eps_f[:, None], a, **smooth_kw, **kw)
    np.testing.assert_allclose(plug_sm.drag_N, plug_raw.drag_N, rtol=1e-9, atol=1e-12 * scale)
    np.testing.assert_allclose(plug_sm.drag_on_fluid_N().sum(axis=0), plug_raw.drag_on_fluid_N().sum(axis=0),
                               rtol=1e-9)
    assert not np.allclose(plug_sm.k_sl_kg_m3_s, plug_raw.k_sl_kg_m3_s, rtol=1e-3)
