"""Tier 1: the per-step drag response's pieces (coupling.exchange's response and extra fluid
forces, sim.engines.drag_response's levels and the reaction it hands the fluid)."""
import math

import numpy as np
import pytest

from coupling import BoxMesh, compute_exchange
from sim.engines.drag_response import LEVEL_RATIO, DragResponse, level_of, response_levels


def _state(rng, mesh, n=60):
    p = rng.uniform(0.05, 0.95, (n, 3))
    r = rng.uniform(0.01, 0.06, n)
    v = rng.normal(size=(n, 3))
    u = rng.normal(size=(mesh.n_cells, 3))
    return p, v, r, u, np.ones(mesh.n_cells)


@pytest.mark.parametrize("drag", ["koch_hill", "di_felice"])
def test_the_response_is_the_drag_slope_along_the_slip(drag):
    """Against the drag of the same exchange with the particle's velocity moved by -/+ h
    along its slip: a central difference, independent of drag.tangent_drag_k."""
    mesh = BoxMesh((1.0, 1.0, 1.0), (4, 4, 4))
    p, v, r, u, a = _state(np.random.default_rng(3), mesh)
    kw = dict(gravity_m_s2=(0.0, -9.81, 0.0), drag=drag, porosity="caps")
    res = compute_exchange(mesh, p, v, r, u, a, with_response=True, **kw)
    slip = res.u_f_seen_m_s - v
    unit = slip / np.linalg.norm(slip, axis=1)[:, None]
    h = 1e-6
    ahead = compute_exchange(mesh, p, v - h * unit, r, u, a, **kw).drag_N
    behind = compute_exchange(mesh, p, v + h * unit, r, u, a, **kw).drag_N
    slope = np.einsum("ij,ij->i", ahead - behind, unit) / (2 * h)
    ins = res.inside
    assert ins.sum() > 20
    assert np.allclose(res.response_kg_s[ins], slope[ins], rtol=1e-5)
    assert np.all(res.response_kg_s[~ins] == 0)
    assert np.all(compute_exchange(mesh, p, v, r, u, a, **kw).response_kg_s == 0)


def test_the_fluid_gets_minus_the_drag_plus_the_extra_forces_of_inside_particles():
    mesh = BoxMesh((1.0, 1.0, 1.0), (5, 5, 5))
    rng = np.random.default_rng(4)
    p, v, r, u, a = _state(rng, mesh, 80)
    p[:5] += 2.0                                      # outside: their extra force is lost
    extra = rng.normal(size=(80, 3))
    res = compute_exchange(mesh, p, v, r, u, a, gravity_m_s2=(0.0, -9.81, 0.0),
                           extra_force_on_fluid_N=extra)
    expected = -res.drag_N.sum(axis=0) + extra[res.inside].sum(axis=0)
    assert np.allclose(res.drag_on_fluid_N().sum(axis=0), expected, rtol=0, atol=1e-10)


def test_levels_reach_the_bottom_and_each_body_takes_the_nearest():
    top, count = response_levels(100.0, 0.3)
    assert top * LEVEL_RATIO ** -(count - 1) <= 0.3 < top * LEVEL_RATIO ** -(count - 2)
    levels = top * LEVEL_RATIO ** -np.arange(count)
    nu = np.array([1000.0, 100.0, 100.0 / LEVEL_RATIO ** 1.4, 50.0, 0.3, 0.3 / LEVEL_RATIO])
    k = level_of(nu, top, count)
    assert k[0] == 0 and k[1] == 0 and k[2] == 1 and k[-1] == -1
    for nu_i, k_i in zip(nu[1:5], k[1:5]):
        assert abs(math.log(levels[k_i] / nu_i)) <= 0.5 * math.log(LEVEL_RATIO) + 1e-12


def test_the_reaction_is_what_the_engines_gave_beyond_the_held_drag():
    """A leapfrog trajectory written out step by step: the engine reads at step k the velocity
    s_k that moved the body into step k, so over an interval it applied -b sum s_k dt, and
    the exchange had held +b u_0 dt a step; the fluid gets the opposite of the difference."""
    dt, steps, b = 1e-3, 7, 2.5
    rng = np.random.default_rng(5)
    s = rng.normal(size=(steps + 1, 3))      # s[0]: the velocity read at the first exchange
    x0 = rng.normal(size=3)
    x = x0 + np.cumsum(s[1:], axis=0) * dt    # x after each step: moved by the velocity Newton sets
    response = DragResponse(10.0, 3, steps)
    response.last = (np.array([7]), x0[None, :], s[:1], np.array([b]))
    got = response.reaction_on_fluid_N(np.array([3, 7]), np.vstack([np.zeros(3), x[-1]]),
                                       np.vstack([np.zeros(3), s[-1]]), dt)
    expected = b * (s[:steps].sum(axis=0) * dt - steps * dt * s[0]) / (steps * dt)
    assert np.all(got[0] == 0)
    assert np.allclose(got[1], expected, rtol=1e-12, atol=1e-12)
    still = DragResponse(10.0, 3, steps)
    still.last = (np.array([7]), x0[None, :], s[:1], np.array([b]))
    moving = x0 + steps * dt * s[0]          # at its exchanged velocity throughout: nothing to add
    assert np.allclose(still.reaction_on_fluid_N(np.array([7]), moving[None, :], s[:1], dt), 0, atol=1e-12)


def test_the_fluid_force_on_a_node_now_is_the_held_one_less_the_response_since():
    """What the impact reporter adds for the fluid: the held drag + buoyancy, less
    b (u - u_n) for the nodes on a level (a node the exchange did not see gets nothing)."""
    from types import SimpleNamespace
    from sim.engines.coupling import FluidCoupling
    nodes = np.array([4, 9, 12])
    ids = np.array([1, 4, 12])                       # grain 1, nodes 4 and 12 were exchanged
    held = np.array([[1.0, 0, 0], [0, 2.0, 0], [0, 0, 3.0]])
    response = DragResponse(10.0, 3, 5)
    u_n = np.array([[0.0, 0, 0], [0.1, 0, 0], [0, 0.2, 0]])
    b = np.array([7.0, 2.0, 0.5])
    response.last = (ids, np.zeros((3, 3)), u_n, b)
    fc = FluidCoupling.__new__(FluidCoupling)
    fc.built = SimpleNamespace(placed=SimpleNamespace(body_ids=nodes), drag_response=response)
    fc.last = SimpleNamespace(drag_N=held, buoyancy_N=np.zeros((3, 3)))
    fc.last_ids = ids
    u_now = np.array([[0.3, 0, 0], [5.0, 5.0, 5.0], [0, 0.6, 0]])   # rows: nodes 4, 9, 12
    got = fc.fluid_forces_on_nodes_N(u_now)
    assert np.allclose(got[0], held[1] - 2.0 * (u_now[0] - u_n[1]))
    assert np.all(got[1] == 0)
    assert np.allclose(got[2], held[2] - 0.5 * (u_now[2] - u_n[2]))
    assert np.allclose(fc.fluid_forces_on_nodes_N(), [held[1], [0, 0, 0], held[2]])
