"""Coupling physics (coupling/): drag laws, porosity, buoyancy, cell mapping, exchange.
Pure numpy, no solver, no YADE."""
import math

import numpy as np
import pytest

from base.families import BUOYANCY_MODELS, DRAG_LAWS, POROSITY_METHODS
from base.fluid import FluidSpec
from base.geometry import Channel
from base.validate import ParameterError
from coupling import (BoxMesh, MappingError, compute_exchange, coupling_interval_ok, drag_law,
                      drag_per_particle, fluid_fraction, particle_volumes_m3, relaxation_time_s,
                      stokes_relaxation_time_s, unit_ball_samples)
from coupling.drag import koch_hill_f0
from fluid import write_channel_case

MU, RHO, D = 1e-3, 1000.0, 0.04
N_S = 512
FACE_TOL = 1 / (2 * N_S) + 1e-12        # one axis-aligned cut: exact by construction


def stokes_ratio(law, eps_p, re):
    """V_p k over 3 pi mu d: the law's drag relative to Stokes'."""
    k = drag_law(law)(eps_p, re, MU, D)
    return (math.pi / 6 * D ** 3) * k / (3 * math.pi * MU * D)


# ------------------------------------------------------------------------------------ drag
def test_dilute_limit_is_stokes():
    # Koch-Hill: error ~ 3 sqrt(eps_p/2) + F3(0)/2 Re = O(eps_p^1/2) + O(Re)
    # Wen-Yu (model B: eps_f^-3.65 on the force): error ~ 3.65 eps_p + 0.15 Re^0.687
    prev = {"koch_hill": np.inf, "wen_yu": np.inf}
    for x in (1e-3, 1e-5, 1e-7, 1e-9):
        kh = abs(stokes_ratio("koch_hill", x, x) - 1)
        wy = abs(stokes_ratio("wen_yu", x, x) - 1)
        assert kh <= 1.2 * (3 * math.sqrt(x / 2) + 0.0453 * x) and kh < prev["koch_hill"]
        assert wy <= 1.2 * (3.65 * x + 0.15 * x ** 0.687) and wy < prev["wen_yu"]
        prev = {"koch_hill": kh, "wen_yu": wy}
    assert prev["koch_hill"] < 1e-4 and prev["wen_yu"] < 1e-6
    # Di Felice's Cd = (0.63 + 4.8/sqrt(Re))^2 has Cd Re -> 23.04, not 24: 0.96 x Stokes
    assert stokes_ratio("di_felice", 1e-9, 1e-12) == pytest.approx(23.04 / 24, rel=1e-5)


def test_koch_hill_f0_switch_at_0_4():
    e = 0.4
    low = ((1 + 3 * math.sqrt(e / 2) + 135 / 64 * e * math.log(e) + 16.14 * e)
           / (1 + 0.681 * e - 8.48 * e ** 2 + 8.16 * e ** 3))
    high = 10 * e / (1 - e) ** 3
    assert koch_hill_f0(np.nextafter(0.4, 0)) == pytest.approx(low, rel=1e-12)
    assert koch_hill_f0(0.4) == pytest.approx(high, rel=1e-15)
    jump = (high - low) / high               # the published fit is not continuous: +1.03 %
    assert 0.0100 < jump < 0.0106
    for x in (np.nextafter(0.4, 0), 0.4):
        b = drag_law("koch_hill")(x, 10.0, MU, D)
        assert np.isfinite(b) and b > 0


def test_drag_positive_finite_and_none_zero():
    eps = np.linspace(1e-6, 0.7, 141)[:, None]
    re = np.concatenate([[0.0], np.logspace(-6, 4, 60)])[None, :]
    for law in ("koch_hill", "koch_hill_eq9_model_a", "di_felice", "wen_yu"):
        b = drag_law(law)(eps, re, MU, D)
        assert b.shape == (141, 61) and np.all(np.isfinite(b)) and np.all(b > 0), law
    assert np.all(drag_law("none")(eps, re, MU, D) == 0)
    assert DRAG_LAWS.names() == ["di_felice", "koch_hill", "koch_hill_eq9_model_a", "none", "wen_yu"]


def test_model_b_coefficients_carry_the_whole_force():
    """Model B (SPEC): each law's V_p k (U_f - U_p) is the whole fluid-particle force, written
    here from the published correlations: Koch-Hill's F = F0 + F3 Re/2 times Stokes' drag at
    the superficial slip, 3 pi mu d eps_f dU; Di Felice's and Wen-Yu's model-A force
    1/2 Cd rho (pi d^2/4) eps_f^(2-chi) dU^2 (chi = Di Felice's, 3.65) over eps_f. The paper's
    literal Eq. 9 (koch_hill_eq9_model_a) is eps_f times Koch-Hill's whole force."""
    for eps_p in (0.05, 0.3, 0.6):
        eps_f = 1 - eps_p
        f0 = (10 * eps_p / eps_f ** 3 if eps_p >= 0.4 else
              (1 + 3 * math.sqrt(eps_p / 2) + 135 / 64 * eps_p * math.log(eps_p) + 16.14 * eps_p)
              / (1 + 0.681 * eps_p - 8.48 * eps_p ** 2 + 8.16 * eps_p ** 3))
        f3 = 0.0673 + 0.212 * eps_p + 0.0232 / eps_f ** 5
        for du in (1e-4, 0.01, 0.5, 3.0):
            re = eps_f * RHO * D * du / MU
            area = math.pi * D ** 2 / 4
            kh = 3 * math.pi * MU * D * eps_f * du * (f0 + f3 * re / 2)
            chi = 3.7 - 0.65 * math.exp(-(1.5 - math.log10(re)) ** 2 / 2)
            df_a = 0.5 * (0.63 + 4.8 / math.sqrt(re)) ** 2 * RHO * area * eps_f ** (2 - chi) * du ** 2
            cd = 24 / re * (1 + 0.15 * re ** 0.687) if re < 1000 else 0.44
            wy_a = 0.5 * cd * RHO * area * eps_f ** (2 - 3.65) * du ** 2
            vp = math.pi / 6 * D ** 3
            for law, f in (("koch_hill", kh), ("koch_hill_eq9_model_a", eps_f * kh),
                           ("di_felice", df_a / eps_f), ("wen_yu", wy_a / eps_f)):
                got = vp * drag_law(law)(eps_p, re, MU, D) * du
                assert got == pytest.approx(f, rel=1e-12), (law, eps_p, du)


def test_relaxation_time_and_coupling_interval():
    rho_p = 2500.0
    tau0 = stokes_relaxation_time_s(rho_p, D, MU)
    assert tau0 == pytest.approx(rho_p * D ** 2 / (18 * MU))
    assert relaxation_time_s(rho_p, D, MU, "koch_hill", 1e-12, 0.0) == pytest.approx(tau0, rel=1e-5)
    dense = relaxation_time_s(rho_p, D, MU, "koch_hill", 0.6, 100.0)
    assert 0 < dense < tau0                  # more drag, faster relaxation
    assert relaxation_time_s(rho_p, D, MU, "none", 0.3, 1.0) == np.inf
    assert coupling_interval_ok(0.5 * dense, [dense, tau0]) is None
    msg = coupling_interval_ok(2 * dense, [dense, tau0])
    assert isinstance(msg, str) and "relaxation time" in msg and f"{dense:g}" in msg


@pytest.mark.parametrize("law", ["koch_hill", "di_felice", "wen_yu"])
def test_relaxation_time_is_the_drag_tangent(law):
    """tau_p = m / (dF/dw) along the slip (the explicit update's rate, relaxation_time_s):
    against a central difference of the per-particle drag in the slip (step 1e-5 relative:
    error ~1e-10), over dilute to packed and creeping to inertial; at high Re_p Koch-Hill's
    tangent is up to twice the secant V_p k (F = a w + b w^2)."""
    from coupling.drag import shortest_relaxation_time_s
    rho_p, vp = 2500.0, math.pi / 6 * D ** 3
    for eps_p in (1e-3, 0.3, 0.6):
        for w in (1e-4, 0.05, 3.0):
            f = [drag_per_particle(law, eps_p, [[s, 0, 0]], [[0, 0, 0]], D, RHO, MU)[0, 0]
                 for s in (w * (1 - 1e-5), w * (1 + 1e-5))]
            slope = (f[1] - f[0]) / (2e-5 * w)
            re = (1 - eps_p) * RHO * D * w / MU
            tau = float(relaxation_time_s(rho_p, D, MU, law, eps_p, re))
            assert tau * slope / (rho_p * vp) == pytest.approx(1.0, rel=1e-6), (eps_p, w)
    re = (1 - 0.6) * RHO * D * 10.0 / MU
    secant = rho_p / drag_law("koch_hill")(0.6, re, MU, D)
    tangent = float(relaxation_time_s(rho_p, D, MU, "koch_hill", 0.6, re))
    assert tangent == pytest.approx(secant / 2, rel=1e-3)
    # every law stiffens with the slip here: the shortest is at the fastest slip
    shortest = shortest_relaxation_time_s(rho_p, D, MU, RHO, law, 0.6, 10.0)
    assert shortest == pytest.approx(float(relaxation_time_s(rho_p, D, MU, law, 0.6, re)), rel=1e-9)


# ------------------------------------------------------------------------------- porosity
def cap_fraction(h):
    """Volume fraction of the unit ball beyond the plane at signed distance h from its centre."""
    a = 1 - h
    return a * a * (3 - a) / 4


def ball_orthant_fraction(a, b, c, n=1500):
    """Fraction of the unit ball with x > a, y > b, z > c (z exact, midpoint rule in x, y)."""
    x = (np.arange(n) + 0.5) / n * 2 - 1
    X, Y = np.meshgrid(x, x, indexing="ij")
    zt = np.sqrt(np.clip(1 - X ** 2 - Y ** 2, 0, None))
    zl = np.clip(zt - np.maximum(c, -zt), 0, None)
    return float((zl * ((X > a) & (Y > b))).sum() * (2 / n) ** 2 / (4 * math.pi / 3))


def random_particles(rng, n, lo=-0.05, hi=1.05, rmax=0.12):
    return rng.uniform(lo, hi, (n, 3)), rng.uniform(0.005, rmax, n)


@pytest.mark.parametrize("method", ["centre", "divided", "caps"])
def test_volume_conserved_and_outside_counted(method):
    mesh = BoxMesh((1.0, 0.8, 0.6), (5, 4, 3))
    p, r = random_particles(np.random.default_rng(1), 400)
    res = fluid_fraction(mesh, p, r, method, eps_f_min=0.05)
    inside = mesh.inside(p)
    assert res.n_outside == int((~inside).sum()) > 0
    vol = particle_volumes_m3(r[inside]).sum()
    assert ((1 - res.eps_f_unclamped) * mesh.volumes()).sum() == pytest.approx(vol, rel=1e-12)
    assert np.all((res.eps_f >= 0.05) & (res.eps_f <= 1))
    assert res.n_clamped == int((res.eps_f_unclamped < 0.05).sum())
    # outside particles deposit nothing: dropping them changes nothing
    res2 = fluid_fraction(mesh, p[inside], r[inside], method)
    assert np.allclose(res2.eps_f_unclamped, res.eps_f_unclamped, rtol=0, atol=1e-14)
    assert res2.n_outside == 0


def test_samples_equal_weight_and_marginals():
    s = unit_ball_samples(N_S)
    assert s.shape == (N_S, 3)
    assert np.abs(s.mean(axis=0)).max() < 1e-12
    assert (s ** 2).sum(axis=1).mean() == pytest.approx(3 / 5, abs=2e-3)   # <r^2> of the ball
    assert np.sqrt((s ** 2).sum(axis=1)).max() < 1.02


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_sphere_straddling_a_face(axis):
    n = [1, 1, 1]
    n[axis] = 2
    mesh = BoxMesh((1.0, 1.0, 1.0), n)
    r = 0.2
    for h in np.linspace(-0.95, 0.95, 39):           # centre at h r below the face at 0.5
        p = np.full(3, 0.5)
        p[axis] = 0.5 - h * r
        res = fluid_fraction(mesh, p[None], [r], "divided", n_samples=N_S)
        frac_hi = res.solid_volume_m3[1] / particle_volumes_m3(r)
        assert abs(frac_hi - cap_fraction(h)) <= FACE_TOL, h
        # centre method: all on the centre's side
        c = fluid_fraction(mesh, p[None], [r], "centre")
        assert c.solid_volume_m3[0 if h > 0 else 1] == pytest.approx(particle_volumes_m3(r))


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.1), (-0.5, 0.4, -0.6)])
def test_sphere_at_a_corner(offset):
    mesh = BoxMesh((1.0, 1.0, 1.0), (2, 2, 2))
    r = 0.25
    p = 0.5 - r * np.array(offset)               # the corner is at offset r from the centre
    res = fluid_fraction(mesh, p[None], [r], "divided", n_samples=N_S)
    frac = res.solid_volume_m3 / particle_volumes_m3(r)
    assert frac.sum() == pytest.approx(1.0, rel=1e-12)
    for cell in range(8):
        i, j, k = cell & 1, (cell >> 1) & 1, cell >> 2
        # cell (1,1,1) is x > corner: in ball units, x' > offset; cell 0: -x' > -offset
        sgn = np.array([1 if q else -1 for q in (i, j, k)])
        exact = ball_orthant_fraction(*(sgn * np.array(offset)))
        # two or three cuts are not exact by construction: no worse than n independent
        # uniform samples at two standard errors, sqrt(p (1 - p) / n)
        tol = 2.0 * math.sqrt(exact * (1.0 - exact) / N_S)
        assert abs(frac[cell] - exact) <= tol, (cell, frac[cell], exact, tol)


CAPS_CORNER_TOL = 0.025     # the product of the three cap shares against the exact octant


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_caps_across_one_face_is_the_exact_cap(axis):
    n = [1, 1, 1]
    n[axis] = 2
    mesh = BoxMesh((1.0, 1.0, 1.0), n)
    r = 0.2
    for h in np.linspace(-0.99, 0.99, 67):
        p = np.full(3, 0.5)
        p[axis] = 0.5 - h * r
        res = fluid_fraction(mesh, p[None], [r], "caps")
        assert res.solid_volume_m3[1] / particle_volumes_m3(r) == pytest.approx(cap_fraction(h), abs=1e-12)


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.1), (-0.5, 0.4, -0.6), (0.5, 0.5, 0.5)])
def test_caps_at_a_corner_within_the_product_bound(offset):
    mesh = BoxMesh((1.0, 1.0, 1.0), (2, 2, 2))
    r = 0.25
    p = 0.5 - r * np.array(offset)
    frac = fluid_fraction(mesh, p[None], [r], "caps").solid_volume_m3 / particle_volumes_m3(r)
    assert frac.sum() == pytest.approx(1.0, rel=1e-12)
    for cell in range(8):
        sgn = np.array([1 if q else -1 for q in (cell & 1, (cell >> 1) & 1, cell >> 2)])
        exact = ball_orthant_fraction(*(sgn * np.array(offset)), n=600)
        assert abs(frac[cell] - exact) <= CAPS_CORNER_TOL, (cell, frac[cell], exact)


def test_caps_slabs_of_a_sphere_larger_than_a_cell_are_exact():
    mesh = BoxMesh((1.0, 1.0, 1.0), (10, 10, 10))
    p, r = np.array([[0.52, 0.47, 0.5]]), 0.33
    frac = (fluid_fraction(mesh, p, [r], "caps", eps_f_min=0.01).solid_volume_m3
            / particle_volumes_m3(r)).reshape(10, 10, 10)          # [k, j, i]
    for axis, sum_axes in ((0, (0, 1)), (1, (0, 2)), (2, (1, 2))):
        slab = frac.sum(axis=sum_axes)
        for m in range(10):
            h_lo, h_hi = (p[0, axis] - 0.1 * m) / r, (p[0, axis] - 0.1 * (m + 1)) / r
            exact = cap_fraction(np.clip(-h_lo, -1, 1)) - cap_fraction(np.clip(-h_hi, -1, 1))
            assert slab[m] == pytest.approx(exact, abs=1e-12), (axis, m)


def test_caps_of_narrow_and_wide_spheres_in_one_call_have_exact_slabs():
    """Spheres within two cells of each axis and spheres wider than that (weighed apart),
    some pressed into the walls, in one call: each particle's rows in particle order, and its
    share in every slab of every axis the exact one (a wall's outside goes to its cell)."""
    from coupling.porosity import cap_weights
    mesh = BoxMesh((1.0, 0.8, 0.6), (5, 4, 3))                       # 0.2 m cells
    rng = np.random.default_rng(3)
    r = rng.permutation(np.concatenate([rng.uniform(0.02, 0.1, 30), rng.uniform(0.15, 0.4, 10)]))
    p = rng.uniform(0.0, 1.0, (40, 3)) * np.array(mesh.size_m)
    w = cap_weights(mesh, p, r)
    assert np.all(np.diff(w.particle) >= 0)
    n = mesh.n_cells_xyz
    k, j, i = np.unravel_index(w.cell, (n[2], n[1], n[0]))
    for particle in range(40):
        rows = w.particle == particle
        for axis, slab_of in ((0, i), (1, j), (2, k)):
            slab = np.bincount(slab_of[rows], w.weight[rows], minlength=n[axis])
            faces = 0.2 * np.arange(n[axis] + 1.0)
            faces[0], faces[-1] = -np.inf, np.inf
            h = np.clip((faces - p[particle, axis]) / r[particle], -1.0, 1.0)
            assert slab == pytest.approx(cap_fraction(h[:-1]) - cap_fraction(h[1:]), abs=1e-12)


def test_caps_change_continuously_as_a_sphere_moves():
    """Issue 16: a creeping grain's eps_f must not step. Moving a sphere by dx changes each
    caps weight by at most max|dF/dx| dx / r = 0.75 dx / r summed over the axes it moves
    along (F the ball's marginal); divided's weights jump by whole samples (1/512)."""
    from coupling.porosity import cap_weights, divided_weights
    mesh = BoxMesh((0.6, 0.6, 0.6), (4, 4, 4))
    r, dx = 0.04, 1e-5
    x = np.linspace(0.11, 0.19, 8001)                   # across the edge at x = y = 0.15
    path = np.column_stack([x, x, np.full_like(x, 0.3)])
    def per_position(w):                                # (positions, cells) weights
        out = np.zeros((len(x), mesh.n_cells))
        np.add.at(out, (w.particle, w.cell), w.weight)
        return out
    caps = per_position(cap_weights(mesh, path, np.full(len(x), r)))
    assert np.abs(np.diff(caps, axis=0)).max() <= 2 * 0.75 * dx / r * (1 + 1e-9)
    divided = per_position(divided_weights(mesh, path, np.full(len(x), r)))
    assert np.abs(np.diff(divided, axis=0)).max() >= 1 / 512 - 1e-12


def test_particle_larger_than_a_cell():
    mesh = BoxMesh((1.0, 1.0, 1.0), (10, 10, 10))
    p, r = np.array([[0.52, 0.47, 0.5]]), 0.33
    vp = particle_volumes_m3(r)
    res = fluid_fraction(mesh, p, [r], "divided", eps_f_min=0.01)
    frac = (res.solid_volume_m3 / vp).reshape(10, 10, 10)          # [k, j, i]
    assert frac.sum() == pytest.approx(1.0, rel=1e-12)
    assert np.count_nonzero(frac) > 100                             # ~ 150 cells covered
    # each slab of cells is bounded by two faces: its share is within 2 x 1/(2n)
    for axis, sum_axes in ((0, (0, 1)), (1, (0, 2)), (2, (1, 2))):
        slab = frac.sum(axis=sum_axes)
        for m in range(10):
            h_lo = (p[0, axis] - 0.1 * m) / r          # signed distances of the slab faces
            h_hi = (p[0, axis] - 0.1 * (m + 1)) / r
            exact = cap_fraction(np.clip(-h_lo, -1, 1)) - cap_fraction(np.clip(-h_hi, -1, 1))
            assert abs(slab[m] - exact) <= 2 * FACE_TOL, (axis, m)
    # centre: the whole sphere (0.15 m3) in one 1e-3 m3 cell: clamped, and counted
    c = fluid_fraction(mesh, p, [r], "centre", eps_f_min=0.05)
    assert c.n_clamped == 1 and c.eps_f.min() == 0.05
    assert c.eps_f_unclamped.min() == pytest.approx(1 - vp / 1e-3)


def test_clamping_counted_and_none():
    mesh = BoxMesh((1.0, 1.0, 1.0), (4, 4, 4))
    rng = np.random.default_rng(3)
    p = np.vstack([rng.uniform(0.0, 0.25, (60, 3)), rng.uniform(0.5, 0.75, (5, 3))])
    r = np.full(65, 0.03)
    res = fluid_fraction(mesh, p, r, "centre", eps_f_min=0.6)
    assert res.eps_f_unclamped[0] < 0.6 and res.n_clamped == 1 and res.eps_f[0] == 0.6
    none = fluid_fraction(mesh, p, r, "none")
    assert np.all(none.eps_f == 1) and none.n_clamped == 0
    with pytest.raises(ParameterError, match=r"fluid.eps_f_min=0.*range"):
        fluid_fraction(mesh, p, r, "centre", eps_f_min=0)


@pytest.mark.parametrize("method", ["divided", "centre"])
def test_sphere_larger_than_a_cell_beside_empty_cells(method):
    """Hard case (issue 8): one sphere of radius 1.7 cells in water flowing at 1 m/s, the
    rest of the mesh empty. eps_f stays in [eps_f_min, 1]; cells no sample point (divided)
    or centre (centre) reaches are exactly 1 with Ksl = 0 and Us = 0; the sphere's volume is
    conserved before the clamp, and what the clamp removes is what the clamped cells lose
    (sum (eps_f - eps_f_unclamped) V over them); the drag is finite, along the flow, the law's
    V_p k (U - u) at the eps_p the sphere sees (at most 1 - eps_f_min), and the
    fluid gets exactly minus it (momentum consistency, to rounding)."""
    mesh = BoxMesh((1.0, 0.5, 0.5), (10, 5, 5))                   # 0.1 m cells
    centre, r = np.array([[0.3, 0.25, 0.25]]), 0.17
    fl = FluidSpec()
    vp = particle_volumes_m3(r)
    u = np.tile([1.0, 0.0, 0.0], (mesh.n_cells, 1))
    res = compute_exchange(mesh, centre, [[0.0, 0.0, 0.0]], [r], u, np.ones(mesh.n_cells),
                           gravity_m_s2=(0, -9.81, 0), fluid=fl, porosity=method)
    raw, eps = res.eps_f_unclamped, res.eps_f
    assert np.all((eps >= fl.eps_f_min) & (eps <= 1.0))
    solid = ((1 - raw) * mesh.volumes()).sum()
    assert solid == pytest.approx(vp, rel=1e-12)
    clamped = raw < fl.eps_f_min
    assert res.n_clamped == int(clamped.sum()) >= 1
    removed = ((eps - raw) * mesh.volumes()).sum()
    lost = ((fl.eps_f_min - raw[clamped]) * mesh.cell_volume_m3).sum()
    assert removed == pytest.approx(lost, rel=1e-12)
    assert ((1 - eps) * mesh.volumes()).sum() == pytest.approx(vp - removed, rel=1e-12)
    x = mesh.centres()[:, 0]
    empty = x > 0.3 + r + 0.05 if method == "divided" else res.weights.scatter(np.ones(1)) == 0
    assert empty.sum() >= mesh.n_cells // 2
    assert np.all(eps[empty] == 1.0) and np.all(raw[empty] == 1.0)
    assert np.all(res.k_sl_kg_m3_s[empty] == 0) and np.all(res.u_s_m_s[empty] == 0)
    assert np.all(np.isfinite(res.k_sl_kg_m3_s)) and np.all(np.isfinite(res.drag_N))
    eps_p = float(res.eps_p[0])
    assert 0 < eps_p <= 1 - fl.eps_f_min
    re = (1 - eps_p) * fl.water.rho_kg_m3 * 2 * r * 1.0 / fl.water.mu_Pa_s
    f = vp * drag_law("koch_hill")(eps_p, re, fl.water.mu_Pa_s, 2 * r)
    assert res.drag_N[0] == pytest.approx([f, 0.0, 0.0], rel=1e-12)
    on_fluid = res.drag_on_fluid_N().sum(axis=0)
    assert np.abs(on_fluid + res.drag_N[0]).max() <= 1e-12 * f


# -------------------------------------------------------------------------------- mapping
def test_mapping_matches_channel_case(tmp_path):
    case = write_channel_case(tmp_path / "ch", Channel(), FluidSpec(cell_size_m=0.3),
                              run_blockmesh=False)
    mesh = BoxMesh.from_case(case)
    assert mesh.n_cells_xyz == (30, 7, 4) and mesh.n_cells == case.n_cells
    assert mesh.verify_cells(case.cell_centres(), case.cell_volumes())
    assert np.allclose(mesh.centres(), case.cell_centres(), rtol=0, atol=1e-12)
    assert np.array_equal(mesh.cell_index(case.cell_centres()), np.arange(case.n_cells))
    rng = np.random.default_rng(4)
    pts = rng.uniform(-0.5, 9.5, (2000, 3)) * [1, 0.25, 0.15]
    assert np.array_equal(mesh.cell_index(pts), case.cell_of(pts))
    assert (mesh.cell_index(pts) == -1).sum() > 0
    perm = case.cell_centres().copy()
    perm[[5, 6]] = perm[[6, 5]]
    with pytest.raises(MappingError, match=r"2 of 840 cell centres"):
        mesh.verify_cells(perm)
    # z-fastest order instead of x-fastest
    nx, ny, nz = mesh.n_cells_xyz
    zfast = case.cell_centres().reshape(nz, ny, nx, 3).transpose(2, 1, 0, 3).reshape(-1, 3)
    with pytest.raises(MappingError, match=r"x-fastest"):
        mesh.verify_cells(zfast)
    with pytest.raises(MappingError, match=r"840 cells"):
        mesh.verify_cells(case.cell_centres()[:-1])
    with pytest.raises(MappingError, match=r"volume"):
        mesh.verify_cells(case.cell_centres(), case.cell_volumes() * 1.01)


# ------------------------------------------------------------------------------- exchange
def random_state(rng, mesh, n=300):
    p, r = random_particles(rng, n, rmax=0.09)
    v = rng.normal(size=(n, 3))
    u = rng.normal(size=(mesh.n_cells, 3))
    a = rng.uniform(0, 1, mesh.n_cells)
    return p, v, r, u, a


@pytest.mark.parametrize("porosity", ["centre", "divided", "caps", "none"])
@pytest.mark.parametrize("drag", ["koch_hill", "koch_hill_eq9_model_a", "di_felice", "wen_yu"])
def test_momentum_consistency(porosity, drag):
    mesh = BoxMesh((1.0, 1.0, 1.0), (5, 5, 5))
    p, v, r, u, a = random_state(np.random.default_rng(5), mesh)
    res = compute_exchange(mesh, p, v, r, u, a, gravity_m_s2=(5.6, -8.0, 0.0), drag=drag,
                           porosity=porosity)
    on_particles = res.drag_N.sum(axis=0)
    on_fluid = res.drag_on_fluid_N().sum(axis=0)
    scale = np.abs(res.drag_N).sum()
    assert scale > 0
    assert np.abs(on_particles + on_fluid).max() <= 1e-12 * scale
    assert np.all(res.k_sl_kg_m3_s >= 0)
    out = ~res.inside
    assert res.n_outside == int(out.sum()) > 0
    assert np.all(res.drag_N[out] == 0) and np.all(res.buoyancy_N[out] == 0)


def test_still_fluid_and_uniform_particles():
    mesh = BoxMesh((1.0, 1.0, 1.0), (4, 4, 4))
    p, v, r, u, a = random_state(np.random.default_rng(6), mesh, 100)
    res = compute_exchange(mesh, p, np.zeros_like(v), r, np.zeros_like(u), a,
                           gravity_m_s2=(0, -9.81, 0))
    assert np.all(res.drag_N == 0)
    # all particles at one velocity: Us is that velocity wherever Ksl > 0
    vel = np.array([0.3, -0.1, 0.2])
    res = compute_exchange(mesh, p, np.tile(vel, (100, 1)), r, u, a, gravity_m_s2=(0, -9.81, 0))
    k = res.k_sl_kg_m3_s > 0
    assert k.sum() > 10 and np.allclose(res.u_s_m_s[k], vel, rtol=1e-12, atol=0)
    assert np.all(res.u_s_m_s[~k] == 0)


def test_buoyancy_balances_weight_of_neutral_particle():
    mesh = BoxMesh((1.0, 1.0, 1.0), (4, 4, 4))
    fl = FluidSpec()
    g = np.array([5.63, -8.04, 0.0])
    rng = np.random.default_rng(7)
    p, r = rng.uniform(0.1, 0.9, (50, 3)), rng.uniform(0.01, 0.1, 50)
    weight = (fl.water.rho_kg_m3 * particle_volumes_m3(r))[:, None] * g
    ones = np.ones(mesh.n_cells)
    hydro = np.tile(fl.water.rho_kg_m3 * g, (mesh.n_cells, 1))     # grad p at rest in water
    for model in ("archimedes", "pressure_gradient"):
        res = compute_exchange(mesh, p, np.zeros((50, 3)), r, np.zeros((mesh.n_cells, 3)), ones,
                               gravity_m_s2=g, fluid=fl, grad_p_Pa_m=hydro, buoyancy=model)
        assert np.abs(res.buoyancy_N + weight).max() <= 1e-12 * np.abs(weight).max(), model
    # in air: the mixture density is the air's
    res = compute_exchange(mesh, p, np.zeros((50, 3)), r, np.zeros((mesh.n_cells, 3)),
                           0 * ones, gravity_m_s2=g, fluid=fl)
    assert np.allclose(res.buoyancy_N, -weight * fl.air.rho_kg_m3 / fl.water.rho_kg_m3)
    res = compute_exchange(mesh, p, np.zeros((50, 3)), r, np.zeros((mesh.n_cells, 3)), ones,
                           gravity_m_s2=g, buoyancy="none")
    assert np.all(res.buoyancy_N == 0)
    with pytest.raises(ParameterError, match=r"grad_p_Pa_m"):
        compute_exchange(mesh, p, np.zeros((50, 3)), r, np.zeros((mesh.n_cells, 3)), ones,
                         gravity_m_s2=g, buoyancy="pressure_gradient")


def test_single_particle_sees_its_cell():
    mesh = BoxMesh((1.0, 1.0, 1.0), (2, 2, 2))
    u = np.tile([0.2, 0.0, 0.0], (8, 1))
    res = compute_exchange(mesh, [[0.25, 0.25, 0.25]], [[0.0, 0.0, 0.0]], [0.02], u,
                           np.ones(8), gravity_m_s2=(0, -9.81, 0), porosity="centre")
    eps_p = particle_volumes_m3(0.02) / 0.125
    assert res.eps_p[0] == pytest.approx(eps_p) and res.eps_f[0] == pytest.approx(1 - eps_p)
    re = (1 - eps_p) * 1000 * 0.04 * 0.2 / 1e-3
    # Koch-Hill model B written out: F times Stokes at the superficial slip, 3 pi mu d eps_f dU
    f0 = ((1 + 3 * math.sqrt(eps_p / 2) + 135 / 64 * eps_p * math.log(eps_p) + 16.14 * eps_p)
          / (1 + 0.681 * eps_p - 8.48 * eps_p ** 2 + 8.16 * eps_p ** 3))
    f3 = 0.0673 + 0.212 * eps_p + 0.0232 / (1 - eps_p) ** 5
    f = 3 * math.pi * 1e-3 * 0.04 * (1 - eps_p) * 0.2 * (f0 + f3 * re / 2)
    assert res.drag_N[0] == pytest.approx([f, 0, 0], rel=1e-12)
    assert res.k_sl_kg_m3_s[0] == pytest.approx(f / 0.2 / 0.125, rel=1e-12)


def test_unknown_names_list_valid_ones():
    mesh = BoxMesh((1.0, 1.0, 1.0), (2, 2, 2))
    args = (mesh, [[0.5, 0.5, 0.5]], [[0, 0, 0]], [0.1], np.zeros((8, 3)), np.ones(8))
    with pytest.raises(ParameterError, match=r"drag law='ergun'.*\['di_felice', 'koch_hill', "
                                             r"'koch_hill_eq9_model_a', 'none', 'wen_yu'\]"):
        compute_exchange(*args, gravity_m_s2=(0, -9.81, 0), drag="ergun")
    with pytest.raises(ParameterError, match=r"porosity method='voronoi'.*\['caps', 'centre', "
                                             r"'divided', 'none'\]"):
        compute_exchange(*args, gravity_m_s2=(0, -9.81, 0), porosity="voronoi")
    with pytest.raises(ParameterError, match=r"buoyancy model='lift'.*\['archimedes', 'none', "
                                             r"'pressure_gradient'\]"):
        compute_exchange(*args, gravity_m_s2=(0, -9.81, 0), buoyancy="lift")
    assert "none" in POROSITY_METHODS and "none" in BUOYANCY_MODELS


def test_divided_weights_are_each_sample_points_cell():
    """The divided weights of each particle are the shares of its sample points in each cell,
    counted point by point here (a point outside the box goes to the nearest boundary cell):
    across one face, an edge or a corner, and for spheres larger than a cell."""
    from coupling.porosity import divided_weights
    mesh = BoxMesh((1.0, 0.8, 0.6), (10, 8, 6))
    p, r = random_particles(np.random.default_rng(7), 300, rmax=0.15)
    w = divided_weights(mesh, p, r, n_samples=N_S)
    s = unit_ball_samples(N_S)
    h = np.array(mesh.cell_size_m)
    for k in np.flatnonzero(mesh.inside(p)):
        ijk = np.floor((p[k] + r[k] * s) / h).astype(int)
        ijk = np.clip(ijk, 0, np.array(mesh.n_cells_xyz) - 1)
        cells, counts = np.unique(mesh.flat_index(ijk), return_counts=True)
        mine = w.particle == k
        order = np.argsort(w.cell[mine])
        np.testing.assert_array_equal(w.cell[mine][order], cells)
        np.testing.assert_array_equal(w.weight[mine][order], counts / N_S)
