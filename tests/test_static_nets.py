"""Tier 2: statics of bonded nets against theory — a cantilever chain and a hanging net.

Convergence (dynamic relaxation: mass scaling and kinetic damping, ``RunControl``): the run
stops when, at two consecutive checks, YADE's unbalanced-force ratio (mean resultant force on
free bodies over mean interaction force) is below the stated ratio; the residual force is
then that fraction of the load, inside the tolerances below.
"""
import numpy as np
import pytest

pytest.importorskip("yade")

from barrier_builders.barrier_types import barrier_net
from barrier_builders.parallel_bond import section
from base.materials import BondProperties
from base.scene import Barrier, Outputs, PointLoad, RunControl, Scene
from sim.build import build
from sim.run import run

K_N = 2e8
RADIUS_M = 0.005


def relax_run(**kw):
    kw.setdefault("static_unbalanced_ratio", 1e-4)
    return RunControl(end_time_s=1e7, dt_safety=0.9, relaxation="mass_scaled",
                      static_check_interval_steps=100, **kw)


# (shear_to_normal, bonds, spacing_m, radius_multiplier): the paper's bond, soft and stiff
# shear, long and short chains, a thin bond. With v = 0 kinetic-damping stops, all but the
# fifth and sixth blew up at dt_safety 0.9 (they pumped the stiff modes: build.KineticDamping).
CHAINS = [(0.5, 5, 0.05, 1.0), (0.2, 2, 0.2, 1.0), (0.5, 10, 0.02, 1.0), (0.2, 5, 0.05, 1.0),
          (1.0, 5, 0.02, 1.0), (2.0, 5, 0.05, 1.0), (0.5, 5, 0.05, 0.5)]


@pytest.mark.parametrize("shear_to_normal,n_bonds,length,radius_multiplier", CHAINS)
def test_cantilever_chain_matches_discrete_beam_theory(tmp_path, monkeypatch, shear_to_normal,
                                                       n_bonds, length, radius_multiplier):
    """Chain of N bonds of length L along z, first node clamped, tip load P along x, relaxed
    at dt_safety 0.9: it comes to rest (within a step cap) where beam theory puts it.

    Each bond is a shear spring k_s A at its mid-point and a bending spring k_n I; with the
    tip load the shear force is P in every bond and the bending moment at bond k is P a_k,
    a_k = (k - 1/2) L the distance from the bond's mid-point to the tip. Castigliano on
    U = sum P^2 / (2 k_s A) + sum (P a_k)^2 / (2 k_n I) gives
        tip deflection  delta = N P / (k_s A) + P L^2 (N^3/3 - N/12) / (k_n I)
        tip rotation    theta = P L (N^2 / 2) / (k_n I)          (sum of a_k = N^2 L / 2)
    (the continuous-beam limit with EI = k_n I L, plus the bonds' shear compliance).
    The load is small (delta / length < 1e-3), so geometric nonlinearity is < 1e-6."""
    from yade import O
    from sim.params import MAX_STEPS_ENV
    monkeypatch.setenv(MAX_STEPS_ENV, "30000")     # a run that never comes to rest stops here
    load_N = 1e-5
    tip = (0.0, RADIUS_M, n_bonds * length)
    props = BondProperties(k_n_per_area_N_m3=K_N, shear_to_normal=shear_to_normal,
                           radius_multiplier=radius_multiplier, sigma_c_Pa=np.inf, tau_c_Pa=np.inf)
    scene = Scene(name="cantilever", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain",
                                  net_params=(("node_count", n_bonds + 1), ("spacing_m", length)),
                                  single_wire=props),
                  point_loads=(PointLoad(points_m=(tip,), force_N=(load_N, 0.0, 0.0)),),
                  outputs=Outputs(h5_path=str(tmp_path / "cantilever.h5"), report_interval_s=1e3),
                  run=relax_run())
    built = build(scene)
    run(built, progress=False)
    assert built.static_reached
    st = O.bodies[int(built.placed.body_ids[-1])].state
    delta = st.pos[0] - tip[0]
    theta = st.ori.toRotationVector()[1]
    area, inertia, _ = section(radius_multiplier * RADIUS_M)
    k_sA, k_nI = shear_to_normal * K_N * area, K_N * inertia
    delta_theory = n_bonds * load_N / k_sA + load_N * length**2 * (n_bonds**3 / 3 - n_bonds / 12) / k_nI
    theta_theory = load_N * length * n_bonds**2 / 2 / k_nI
    # at rest to the unbalanced-force ratio u, each of the N free nodes may keep a residual of
    # about u P; a residual on a node moves the tip by at most what P does there, so the tip
    # is off by at most N u of its deflection (and rotation)
    tol = n_bonds * scene.run.static_unbalanced_ratio
    assert abs(delta / delta_theory - 1) < tol
    assert abs(theta / theta_theory - 1) < tol


def test_the_bonds_report_has_eq_22_at_rest_whatever_the_breakage_check_last_read(tmp_path, monkeypatch):
    """The cantilever of 5 bonds of 0.05 m, tip load P = 1e-5 N along x, relaxed; the breakage
    check reads the bonds at the start only (its intervals longer than the run). At rest the
    clamped bond carries the bending moment P a_1, a_1 = 4.5 L from its mid-point to the tip,
    the shear P and no axial force, so Eq. 22 gives sigma_max = P a_1 R / I = 22.9 Pa and
    tau_max = P / A = 0.13 Pa: the last report's largest stress and, against sigma_c = 1e4 Pa,
    its utilisation; within the static check's N u of the load, as the tip above."""
    import h5py
    from sim.params import MAX_STEPS_ENV
    monkeypatch.setenv(MAX_STEPS_ENV, "30000")
    n_bonds, length, load_N, strength_Pa = 5, 0.05, 1e-5, 1e4
    props = BondProperties(k_n_per_area_N_m3=K_N, shear_to_normal=0.5, sigma_c_Pa=strength_Pa,
                           tau_c_Pa=strength_Pa)
    scene = Scene(name="cantilever", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain",
                                  net_params=(("node_count", n_bonds + 1), ("spacing_m", length)),
                                  single_wire=props, breakage_max_interval_steps=10**7,
                                  breakage_sweep_interval_steps=10**7),
                  point_loads=(PointLoad(points_m=((0.0, RADIUS_M, n_bonds * length),), force_N=(load_N, 0.0, 0.0)),),
                  outputs=Outputs(h5_path=str(tmp_path / "stress.h5"), report_interval_s=1e3),
                  run=relax_run())
    built = build(scene)
    run(built, progress=False)
    assert built.static_reached and built.breakage.bond_reads == n_bonds     # the one read at the start
    area, inertia, _ = section(RADIUS_M)
    sigma_theory = load_N * (n_bonds - 0.5) * length * RADIUS_M / inertia
    with h5py.File(tmp_path / "stress.h5", "r") as f:
        g = f["series/bonds"]
        sigma, utilisation = float(g["max_sigma_Pa"][-1, 0]), float(g["max_utilisation"][-1, 0])
        assert g.attrs["stresses_read"] == "every bond at every report"
    tol = n_bonds * scene.run.static_unbalanced_ratio
    assert abs(sigma / sigma_theory - 1) < tol
    assert abs(utilisation / (sigma_theory / strength_Pa) - 1) < tol
    assert load_N / area < 0.01 * sigma_theory      # the shear's tau_max is not what sets it


def test_static_run_with_checkpoints_stops_at_rest(tmp_path, monkeypatch):
    """A relaxation that checkpoints (and so reloads itself) on the way still stops when the
    static check says it is at rest, at the same state as without checkpoints."""
    import dataclasses
    from yade import O
    from sim.params import MAX_STEPS_ENV
    monkeypatch.setenv(MAX_STEPS_ENV, "200000")     # a run that missed its rest stops here
    scene = Scene(name="cantilever", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain", net_params=(("node_count", 6), ("spacing_m", 0.02)),
                                  single_wire=BondProperties(k_n_per_area_N_m3=K_N, sigma_c_Pa=np.inf,
                                                             tau_c_Pa=np.inf)),
                  point_loads=(PointLoad(points_m=((0.0, RADIUS_M, 0.1),), force_N=(1e-5, 0.0, 0.0)),),
                  outputs=Outputs(h5_path=str(tmp_path / "plain.h5"), report_interval_s=1e3),
                  run=relax_run())
    built = build(scene)
    run(built, progress=False)
    plain_steps, plain_tip = O.iter, O.bodies[int(built.placed.body_ids[-1])].state.pos[0]
    assert built.static_reached and plain_steps > 1000
    every_s = 300 * built.dt_s                     # several checkpoints before rest
    scene = dataclasses.replace(scene, outputs=dataclasses.replace(scene.outputs, h5_path=str(tmp_path / "ckpt.h5")),
                                run=dataclasses.replace(scene.run, checkpoint_interval_s=every_s))
    built = build(scene)
    run(built, progress=False)
    assert built.static_reached and O.iter == plain_steps
    assert O.bodies[int(built.placed.body_ids[-1])].state.pos[0] == pytest.approx(plain_tip, rel=1e-9)


def test_checkpoints_without_an_output_file_are_refused():
    from base.validate import ParameterError
    scene = Scene(name="chain", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="chain", net_params=(("node_count", 3), ("spacing_m", 0.02))),
                  outputs=Outputs(h5_path=""), run=relax_run(checkpoint_interval_s=1e-3))
    with pytest.raises(ParameterError, match="run.checkpoint_interval_s=0.001: needs outputs.h5_path"):
        run(build(scene), progress=False)


@pytest.mark.parametrize("shear_to_normal", [1.0, 0.5, 2.0])
def test_hanging_net_reaction_equals_weight(tmp_path, shear_to_normal):
    """A hexagonal net anchored along its top edge, under gravity: at rest the bonds' pull
    on the anchors balances the weight of the free nodes (to the relaxation tolerance)."""
    import h5py
    g = (0.0, -9.81, 0.0)
    scene = Scene(name="hanging", gravity_m_s2=g,
                  barrier=Barrier(barrier_type="hexagonal",
                                  net_params=(("width_m", 0.24), ("height_m", 0.2), ("x0_m", 0.0),
                                              ("anchor_edges", ("top",))),
                                  single_wire=BondProperties(shear_to_normal=shear_to_normal)),
                  outputs=Outputs(h5_path=str(tmp_path / "hanging.h5"), report_interval_s=1e3),
                  run=relax_run(static_unbalanced_ratio=1e-8))
    built = build(scene)
    placed = built.placed
    true_mass = placed.net.node_count * 5300 * 4 / 3 * np.pi * RADIUS_M**3
    weight = (placed.net.node_count - np.count_nonzero(placed.net.anchored)) * true_mass / placed.net.node_count * 9.81
    run(built, progress=False)
    assert built.static_reached
    with h5py.File(scene.outputs.h5_path) as f:
        reaction = f["series/anchors/reaction_N"][-1]
        assert f["series/anchors/reaction_N"].attrs["units"] == "N"
    assert abs(reaction[1] - weight) / weight < 1e-6
    assert np.hypot(reaction[0], reaction[2]) / weight < 1e-6


def _pressed_net_deflection_over_span(span_m, node_force_N, k_n_per_area_N_m3):
    """Largest out-of-plane deflection over the span of a square Barrier I net anchored on
    all four edges with the same force along x on every free node (a uniform pressure)."""
    from yade import O
    net = (("width_m", span_m), ("height_m", span_m), ("x0_m", 0.0),
           ("anchor_edges", ("bottom", "left", "right", "top")))
    layout = barrier_net(Barrier(barrier_type="I", net_params=net))
    points = tuple(tuple(p) for p, fixed in zip(layout.nodes, layout.anchored) if not fixed)
    props = BondProperties(k_n_per_area_N_m3=k_n_per_area_N_m3, sigma_c_Pa=np.inf, tau_c_Pa=np.inf)
    scene = Scene(name="pressed", gravity_m_s2=(0.0, 0.0, 0.0),
                  barrier=Barrier(barrier_type="I", net_params=net, single_wire=props),
                  point_loads=(PointLoad(points_m=points, force_N=(node_force_N, 0.0, 0.0)),),
                  run=relax_run(static_unbalanced_ratio=1e-5))
    built = build(scene)
    run(built, progress=False)
    assert built.static_reached
    x = np.array([O.bodies[int(i)].state.pos[0] for i in built.placed.body_ids])
    return float(x.max()) / span_m


def test_net_similarity_keeps_the_deflection_over_span(monkeypatch):
    """The net similarity of ``sim.debris_impact`` (its docstring): at length scale 1/2 with the
    mesh spacing kept (the paper's 1.2 m span against the quick presets' 0.6 m), a uniform
    pressure halved (each node's force x 1/2) and the bonds' stiffness per area x 1/4 deflect
    the net by nearly the fraction of its span that they do at full scale; the bonds' stiffness
    kept, the half-size net deflects far less (a membrane's deflection over span goes as
    (p L / k)^(1/3): 4^(-1/3) = 0.63 of it, less still with the edges' bending). Within 10 %:
    the wires' bending, which does not scale so, and the mesh's edges, the same spacing cut at
    half the span, keep the similar net a little stiffer."""
    from sim import debris_impact
    from sim.params import MAX_STEPS_ENV
    monkeypatch.setenv(MAX_STEPS_ENV, "200000")
    quick = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["quick"], "preset": "quick"}
    assert quick["length_scale"] == quick["channel_width_m"] / debris_impact.DEFAULTS["channel_width_m"]
    wire = debris_impact.scene_from_params({**quick, "net_similarity": True}).barrier.single_wire
    factor = wire.k_n_per_area_N_m3 / quick["bond_k_n_per_area_N_m3"]      # the scene's own scaling
    assert wire.sigma_c_Pa / quick["bond_strength_Pa"] == pytest.approx(factor)
    full = _pressed_net_deflection_over_span(1.2, 2.0, K_N)
    similar = _pressed_net_deflection_over_span(0.6, 1.0, K_N * factor)
    kept = _pressed_net_deflection_over_span(0.6, 1.0, K_N)
    assert 0.05 < full < 0.3                        # a membrane, not a plate
    assert abs(similar / full - 1) < 0.10, (full, similar)
    assert kept / full < 0.7, (full, kept)
