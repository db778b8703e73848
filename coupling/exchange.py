"""Fluid-particle exchange of one coupling step, pure numpy (no YADE, no I/O).

compute_exchange() takes the particles (positions, velocities, radii), the mesh (mapping.BoxMesh)
and the fluid fields per cell (U interstitial, alpha, optionally grad p) and returns, per cell,
eps_f, Ksl and Us for FluidClient.step(), and per particle the drag and buoyancy forces.

Interpolation. Each inside particle i has cell weights w_ic (porosity.CellWeights: weight 1 on
the centre's cell for centre/none, the sample fractions for divided), sum_c w_ic = 1. It sees the
weighted means of the cell quantities: U_i = sum_c w_ic U_c, and likewise eps_p = 1 - eps_f
(clamped), rho and mu of the mixture (alpha rho_w + (1 - alpha) rho_a, same for mu) and grad p.
Its drag is F_i = c_i (U_i - u_i), c_i = V_p k_i [N s/m], k the drag law's model-B coefficient.

Momentum consistency. The coefficient is spread with the same weights:
    Ksl_c V_c = sum_i w_ic c_i,        Ksl_c V_c Us_c = sum_i w_ic c_i u_i.
Then the drag the fluid feels in the solver, -Ksl (U - Us) per unit volume, sums to
    sum_c Ksl_c V_c (U_c - Us_c) = sum_i c_i sum_c w_ic U_c - sum_i c_i u_i (sum_c w_ic)
                                 = sum_i c_i (U_i - u_i) = sum_i F_i,
so the fluid gets exactly minus the particles' drag, to rounding, for any weights summing to 1.
``extra_force_on_fluid_N`` adds per-particle forces to the fluid's side alone, spread with the
same weights (Ksl_c V_c Us_c += sum_i w_ic E_i): the reaction of what a particle felt beyond
its exchanged drag since the last exchange (``sim.engines.coupling``'s per-step response).
``with_response`` also returns each particle's drag response to its own velocity along the
slip, V_p (k + Re_p dk/dRe_p) [kg/s] (``drag.tangent_drag_k``).

Smoothing (smoothing.py, S below, "none" by default) changes what the fluid sees, not a bed's
resistance. The solver gets eps_f* = S(eps_f), Ksl* V = eps_f* S(Ksl V / eps_f) and
Ksl* V Us* = S(Ksl V Us); each particle keeps the clamped eps_f of its own cells for its drag
law and sees the smoothed superficial velocity there as an interstitial one,
U_i = sum_c w_ic S(eps_f* U)_c / eps_f_c. S is symmetric on equal cells (sum S(a) b = sum a S(b)),
so the fluid's drag still sums to exactly minus the particles' for any U, and where the
superficial velocity q = eps_f* U is uniform (a bed's seepage, by continuity) S(q) = q and every
particle feels its unsmoothed drag: smoothing spreads a bed's resistance sum Ksl V / eps_f over
the cells without changing it. (Spreading Ksl V itself moves resistance into looser cells,
where the water runs slower, and lowers a block's seepage resistance: bench.smoothing.)

Model B (SPEC): only the drag is exchanged, and it carries the whole fluid-particle force
(drag.py); the solver keeps the full rho g, which together with eps_f rho g is the reaction of
archimedes buoyancy (buoyancy.py). Particles whose centre is
outside the mesh contribute nothing, feel nothing and are counted (n_outside).
"""
from dataclasses import dataclass

import numpy as np

from base.families import (BUOYANCY_MODELS, DEFAULT_BUOYANCY, DEFAULT_DRAG, DEFAULT_POROSITY,
                           DEFAULT_SMOOTHING, DRAG_LAWS, POROSITY_METHODS)
from base.validate import ParameterError, check_range

from .buoyancy import mixture_density
from .drag import particle_drag_coefficient, tangent_drag_k
from .porosity import DEFAULT_N_SAMPLES, fluid_fraction, particle_volumes_m3
from .smoothing import smoother


@dataclass
class ExchangeResult:
    # per cell (solver order)
    eps_f: np.ndarray               # (n,) clamped to [eps_f_min, 1]: send to the solver
    eps_f_unclamped: np.ndarray     # (n,) before clamping and smoothing
    eps_f_particles: np.ndarray     # (n,) clamped, not smoothed: what the particles' drag sees
    k_sl_kg_m3_s: np.ndarray        # (n,) Ksl = sum_i w_ic V_p k_i / V_cell
    u_s_m_s: np.ndarray             # (n, 3) Ksl-weighted mean particle velocity (0 where Ksl = 0)
    # per particle
    drag_N: np.ndarray              # (N, 3)
    buoyancy_N: np.ndarray          # (N, 3)
    k_drag_kg_m3_s: np.ndarray      # (N,) the drag law's k: F_d = V_p k (U_f - U_p)
    response_kg_s: np.ndarray       # (N,) V_p (k + Re_p dk/dRe_p) if with_response, else 0
    eps_p: np.ndarray               # (N,) solid fraction the particle sees
    re_p: np.ndarray                # (N,)
    u_f_seen_m_s: np.ndarray        # (N, 3) fluid velocity the particle sees
    inside: np.ndarray              # (N,) bool, centre inside the mesh
    n_outside: int
    n_clamped: int
    weights: object                 # porosity.CellWeights
    cell_volumes_m3: np.ndarray     # (n,)
    u_f_m_s: np.ndarray             # (n, 3) the fluid velocity used

    def drag_on_fluid_N(self):
        """Per-cell drag force on the fluid, -Ksl (U - Us) V_cell [N] (n, 3)."""
        return -(self.k_sl_kg_m3_s * self.cell_volumes_m3)[:, None] * (self.u_f_m_s - self.u_s_m_s)


def _cell_field(name, value, n, k=None):
    a = np.asarray(value, float)
    shape = (n,) if k is None else (n, k)
    if a.shape != shape:
        raise ParameterError(f"{name}: shape {a.shape}, the mesh needs {shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name}: must be finite")
    return a


def smoothed_coefficients(smooth, eps_f, eps_f_smoothed, k_v, k_v_u):
    """(Ksl V, Ksl V Us) per cell for the solver: eps_f* S(Ksl V / eps_f), which keeps sum Ksl V /
    eps_f (a bed's resistance to a uniform superficial flow), and S(Ksl V Us), which keeps the
    particles' momentum sum; (Ksl V, Ksl V Us) for "none"."""
    return eps_f_smoothed * smooth(k_v / eps_f), smooth(k_v_u)


def compute_exchange(mesh, positions_m, velocities_m_s, radii_m, u_f_m_s, alpha, *,
                     gravity_m_s2, fluid=None, grad_p_Pa_m=None, drag=DEFAULT_DRAG,
                     porosity=DEFAULT_POROSITY, buoyancy=DEFAULT_BUOYANCY, eps_f_min=None,
                     n_samples=DEFAULT_N_SAMPLES, smoothing=DEFAULT_SMOOTHING, smoothing_length_m=0.0,
                     with_response=False, extra_force_on_fluid_N=None):
    """Exchange fields and particle forces (see the module docstring).

    mesh: mapping.BoxMesh; u_f_m_s (n, 3), alpha (n,), grad_p_Pa_m (n, 3) per cell in solver
    order (FluidState.U, .alpha, .gradp); fluid: fluid.FluidSpec (phases, eps_f_min; default
    FluidSpec()); drag, porosity, buoyancy, smoothing: registry names; extra_force_on_fluid_N
    (N, 3) or None."""
    drag_fn = DRAG_LAWS.get(drag)                 # unknown names fail before any work
    POROSITY_METHODS.get(porosity)
    buoy_fn = BUOYANCY_MODELS.get(buoyancy)
    smooth = smoother(smoothing, mesh, smoothing_length_m)
    if fluid is None:
        from base.fluid import FluidSpec
        fluid = FluidSpec()
    eps_min = fluid.eps_f_min if eps_f_min is None else eps_f_min
    check_range("coupling.eps_f_min", eps_min, 0.0, 1.0, lo_open=True, hi_open=True)
    n = mesh.n_cells
    u_f = _cell_field("fluid U", u_f_m_s, n, 3)
    a = np.clip(_cell_field("fluid alpha", alpha, n), 0.0, 1.0)
    gp = None if grad_p_Pa_m is None else _cell_field("fluid grad p", grad_p_Pa_m, n, 3)
    g = np.asarray(gravity_m_s2, float)
    if g.shape != (3,):
        raise ParameterError(f"gravity_m_s2={gravity_m_s2!r}: needs 3 components")

    por = fluid_fraction(mesh, positions_m, radii_m, porosity, eps_min, n_samples)
    eps_f = smooth(por.eps_f)          # a weighted mean of the clamped field: stays in [eps_min, 1]
    w = por.weights
    r = np.asarray(radii_m, float).reshape(-1)
    u_p = np.asarray(velocities_m_s, float).reshape(-1, 3)
    if u_p.shape[0] != r.shape[0]:
        raise ParameterError(f"particles: {u_p.shape[0]} velocities but {r.shape[0]} radii")
    ins = w.inside
    v_p = particle_volumes_m3(r)

    rho_c = mixture_density(a, fluid.water.rho_kg_m3, fluid.air.rho_kg_m3)
    mu_c = a * fluid.water.mu_Pa_s + (1 - a) * fluid.air.mu_Pa_s
    eps_p = w.gather(1.0 - por.eps_f)
    rho_i, mu_i = w.gather(rho_c), w.gather(mu_c)
    u_seen = w.gather(smooth(eps_f[:, None] * u_f) / por.eps_f[:, None])

    N = r.shape[0]
    c = np.zeros(N)
    k_drag = np.zeros(N)
    re = np.zeros(N)
    if ins.any():
        slip = np.linalg.norm(u_seen[ins] - u_p[ins], axis=1)
        c[ins], k_drag[ins], re[ins] = particle_drag_coefficient(
            drag_fn, eps_p[ins], slip, 2 * r[ins], rho_i[ins], mu_i[ins])
    drag_N = c[:, None] * (u_seen - u_p)
    response = np.zeros(N)
    if with_response and ins.any():
        response[ins] = v_p[ins] * tangent_drag_k(drag_fn, eps_p[ins], re[ins], mu_i[ins], 2 * r[ins])

    v_cell = mesh.volumes()
    momentum = c[:, None] * u_p
    if extra_force_on_fluid_N is not None:
        extra = np.asarray(extra_force_on_fluid_N, float)
        if extra.shape != (N, 3):
            raise ParameterError(f"extra_force_on_fluid_N: shape {extra.shape}, needs {(N, 3)}")
        momentum = momentum + extra
    kv, kvu = smoothed_coefficients(smooth, por.eps_f, eps_f, w.scatter(c), w.scatter(momentum))
    u_s = np.zeros((n, 3))
    pos = kv > 0
    u_s[pos] = kvu[pos] / kv[pos, None]

    gp_i = None if gp is None else w.gather(gp)
    buoy = np.zeros((N, 3))
    if ins.any():
        buoy[ins] = buoy_fn(v_p[ins], rho_i[ins], None if gp_i is None else gp_i[ins], g)

    return ExchangeResult(eps_f, por.eps_f_unclamped, por.eps_f, kv / v_cell, u_s, drag_N, buoy, k_drag,
                          response,
                          np.where(ins, eps_p, 0.0), re, u_seen, ins, por.n_outside,
                          por.n_clamped, w, v_cell, u_f)
