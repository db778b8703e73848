"""Drag laws, each returning the coefficient of the model the solver solves (SPEC "Fluid-
particle forces").

Every law is a pure, vectorised function k(eps_p, re_p, mu_f_Pa_s, d_m) -> k [kg/m3/s], the
drag per unit particle volume and unit slip, so that the drag on one particle is

    F_d = V_p k (U_f - U_p),         Ksl = sum V_p k / V_cell            (the solver's term)

with eps_p the solid fraction, eps_f = 1 - eps_p, and the particle Reynolds number of the SPEC

    Re_p = eps_f rho_f d |U_f - U_p| / mu_f                          (superficial slip velocity).

Model B. debrisInterFoam solves -grad p with the full rho g, and the particles feel only
Archimedes' buoyancy, so the drag must carry the whole fluid-particle force, the part that
acts through the pressure gradient included. A model-A coefficient beta_A (the two-fluid
form, F = V_p beta_A / eps_p (U_f - U_p), with -V_p grad p on the particle) becomes
k = beta_A / (eps_p eps_f) (Zhou et al., J. Fluid Mech. 661, 2010; CFDEM's model B).
For drag-coefficient laws, beta_A/eps_p = (3/4) (Cd Re_p) mu_f eps_f^(1 - chi) / d^2
(F_A = 1/2 Cd rho_f (pi d^2/4) eps_f^(2 - chi) |dU| dU, rho_f |dU| = Re_p mu_f / (eps_f d)), so

    k = (3/4) (Cd Re_p) mu_f eps_f^(-chi) / d^2.                                        (*)

Cd Re_p is finite at Re_p = 0 and every k is finite at eps_p = 0 (Stokes: k = 18 mu / d^2).
``koch_hill_eq9_model_a`` is the paper's literal Eq. 9-10, kept to show its effect beside the
consistent default.
"""
import math

import numpy as np

from base.constants import sphere_volume_m3
from base.families import DEFAULT_DRAG, DRAG_LAWS
from base.validate import check_range, positive


def reynolds_number(eps_f, rho_f_kg_m3, d_m, slip_m_s, mu_f_Pa_s):
    """Re_p = eps_f rho_f d |U_f - U_p| / mu_f (SPEC); slip_m_s is |U_f - U_p|."""
    return (np.asarray(eps_f, float) * rho_f_kg_m3 * d_m * np.asarray(slip_m_s, float)
            / mu_f_Pa_s)


def _arrays(eps_p, re_p):
    e = np.asarray(eps_p, float)
    r = np.asarray(re_p, float)
    return e, r, 1.0 - e


def koch_hill_f0(eps_p):
    """Koch & Hill (2001) F0: dilute fit for eps_p < 0.4, 10 eps_p / eps_f^3 from 0.4 (SPEC Eq. 12)."""
    e = np.asarray(eps_p, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        e_ln_e = np.where(e > 0, e * np.log(np.where(e > 0, e, 1.0)), 0.0)
        low = ((1 + 3 * np.sqrt(e / 2) + (135 / 64) * e_ln_e + 16.14 * e)
               / (1 + 0.681 * e - 8.48 * e ** 2 + 8.16 * e ** 3))
        high = 10 * e / (1 - e) ** 3
    return np.where(e < 0.4, low, high)


def koch_hill_f3(eps_p):
    """Koch & Hill (2001) F3 = 0.0673 + 0.212 eps_p + 0.0232 / eps_f^5 (SPEC's eps_f^5 correction)."""
    e = np.asarray(eps_p, float)
    return 0.0673 + 0.212 * e + 0.0232 / (1 - e) ** 5


def koch_hill_f(eps_p, re_p):
    """Koch & Hill's F = F0 + F3 Re_p / 2: the force per particle over Stokes' at the superficial slip."""
    return koch_hill_f0(eps_p) + 0.5 * koch_hill_f3(eps_p) * np.asarray(re_p, float)


@DRAG_LAWS.register("koch_hill")
def koch_hill(eps_p, re_p, mu_f_Pa_s, d_m):
    """k = 18 mu eps_f F / d^2, Koch & Hill, J. Fluid Mech. 448 (2001), model B (SPEC: Eq. 9 over eps_f)."""
    e, r, ef = _arrays(eps_p, re_p)
    return 18 * mu_f_Pa_s * ef * koch_hill_f(e, r) / d_m ** 2


@DRAG_LAWS.register("koch_hill_eq9_model_a")
def koch_hill_eq9_model_a(eps_p, re_p, mu_f_Pa_s, d_m):
    """k = beta / eps_p = 18 mu eps_f^2 F / d^2, the paper's literal Eq. 9-10 (model A: eps_f x the whole force in this solver)."""
    e, r, ef = _arrays(eps_p, re_p)
    return 18 * mu_f_Pa_s * ef ** 2 * koch_hill_f(e, r) / d_m ** 2


def di_felice_chi(re_p):
    """Di Felice's exponent chi = 3.7 - 0.65 exp(-(1.5 - log10 Re_p)^2 / 2); 3.7 as Re_p -> 0."""
    r = np.asarray(re_p, float)
    with np.errstate(divide="ignore"):
        lg = np.log10(np.where(r > 0, r, 1.0))
    return np.where(r > 0, 3.7 - 0.65 * np.exp(-(1.5 - lg) ** 2 / 2), 3.7)


@DRAG_LAWS.register("di_felice")
def di_felice(eps_p, re_p, mu_f_Pa_s, d_m):
    """k = 3/4 (0.63 sqrt(Re_p) + 4.8)^2 mu eps_f^-chi / d^2, Di Felice, Int. J. Multiphase Flow 20 (1994), in (*)."""
    _, r, ef = _arrays(eps_p, re_p)
    cd_re = (0.63 * np.sqrt(r) + 4.8) ** 2          # Cd Re_p
    return 0.75 * cd_re * mu_f_Pa_s * ef ** -di_felice_chi(r) / d_m ** 2


WEN_YU_CHI = 3.65       # Wen & Yu: F_A is the single-sphere drag at the superficial slip x eps_f^-3.65


def schiller_naumann_cd_re(re_p):
    """Cd Re_p for Schiller & Naumann: 24 (1 + 0.15 Re^0.687) below Re = 1000, 0.44 Re above."""
    r = np.asarray(re_p, float)
    return np.where(r < 1000, 24 * (1 + 0.15 * r ** 0.687), 0.44 * r)


@DRAG_LAWS.register("wen_yu")
def wen_yu(eps_p, re_p, mu_f_Pa_s, d_m):
    """k = 3/4 Cd Re_p mu eps_f^-3.65 / d^2, Wen & Yu, Chem. Eng. Prog. Symp. Ser. 62 (1966), Cd of Schiller & Naumann, in (*)."""
    _, r, ef = _arrays(eps_p, re_p)
    return 0.75 * schiller_naumann_cd_re(r) * mu_f_Pa_s * ef ** -WEN_YU_CHI / d_m ** 2


@DRAG_LAWS.register("none")
def no_drag(eps_p, re_p, mu_f_Pa_s, d_m):
    """k = 0: no drag."""
    e, r, _ = _arrays(eps_p, re_p)
    return np.zeros(np.broadcast(e, r).shape)


def drag_law(name):
    """The k function registered as name (ParameterError listing the valid ones otherwise)."""
    return DRAG_LAWS.get(name)


def particle_drag_coefficient(law, eps_p, slip_m_s, d_m, rho_f_kg_m3, mu_f_Pa_s):
    """(c [N s/m], k [kg/m3/s], Re_p) with F_d = c (U_f - U_p), c = V_p k, for particles of
    diameter d_m at slip speed |U_f - U_p| slip_m_s."""
    fn = drag_law(law) if isinstance(law, str) else law
    e = np.asarray(eps_p, float)
    d = np.asarray(d_m, float)
    re = reynolds_number(1 - e, rho_f_kg_m3, d, slip_m_s, mu_f_Pa_s)
    k = fn(e, re, mu_f_Pa_s, d)
    return sphere_volume_m3(d / 2.0) * k, k, re


def drag_per_particle(law, eps_p, u_f_m_s, u_p_m_s, d_m, rho_f_kg_m3, mu_f_Pa_s):
    """F_d [N] (N, 3) = V_p k (U_f - U_p) of particles of diameter d_m."""
    du = np.asarray(u_f_m_s, float) - np.asarray(u_p_m_s, float)
    c, _, _ = particle_drag_coefficient(law, eps_p, np.linalg.norm(du, axis=-1), d_m,
                                        rho_f_kg_m3, mu_f_Pa_s)
    return c[..., None] * du


def stokes_relaxation_time_s(rho_p_kg_m3, d_m, mu_f_Pa_s):
    """tau_p = rho_p d^2 / (18 mu_f): Stokes' relaxation time of a single sphere."""
    return np.asarray(rho_p_kg_m3, float) * np.asarray(d_m, float) ** 2 / (18 * mu_f_Pa_s)


def relaxation_time_s(rho_p_kg_m3, d_m, mu_f_Pa_s, law=DEFAULT_DRAG, eps_p=0.0, re_p=0.0):
    """tau_p [s]: how fast the explicit drag relaxes a particle's slip at (eps_p, Re_p).

    A particle of mass m = rho_p V_p feels F(w) = V_p k(w) w along its slip w = U_f - U_p.
    The exchange holds F(w_n) over a coupling interval dt_c with the fluid velocity frozen, a
    forward-Euler step of m dw/dt = -F(w) + (fixed forces), so a perturbation of the slip
    about its balance evolves as
        dw_{n+1} = (1 - dt_c / tau_p) dw_n,   m / tau_p = dF/dw = V_p (k + w dk/dw),
    the largest eigenvalue of the Jacobian of the vector drag (across the slip it is V_p k,
    smaller). Re_p is proportional to w, so w dk/dw = Re_p dk/dRe_p:
        tau_p = rho_p / (k + Re_p dk/dRe_p).
    The update relaxes monotonically for dt_c <= tau_p, oscillates (decaying) up to 2 tau_p
    and diverges beyond. At Re_p -> 0 and eps_p -> 0 this is Stokes' rho_p d^2 / (18 mu_f);
    where the inertial term dominates (Koch-Hill's F3 Re_p / 2) it is half of rho_p / k.
    Re_p dk/dRe_p is ``tangent_drag_k``. inf for law none."""
    tangent = tangent_drag_k(law, eps_p, re_p, mu_f_Pa_s, d_m)
    rho = np.asarray(rho_p_kg_m3, float)
    with np.errstate(divide="ignore"):
        return np.where(tangent > 0, rho / np.where(tangent > 0, tangent, 1.0), np.inf)


def tangent_drag_k(law, eps_p, re_p, mu_f_Pa_s, d_m):
    """k + Re_p dk/dRe_p [kg/m3/s]: the drag's response to the slip along it, per unit particle
    volume (d(k w)/dw, Re_p proportional to w); a central difference in ln Re_p (relative
    step 1e-4: error ~1e-8)."""
    fn = drag_law(law) if isinstance(law, str) else law
    e = np.asarray(eps_p, float)
    d = np.asarray(d_m, float)
    re = np.asarray(re_p, float)
    h = 1e-4
    k = fn(e, re, mu_f_Pa_s, d)
    up, down = fn(e, re * math.exp(h), mu_f_Pa_s, d), fn(e, re * math.exp(-h), mu_f_Pa_s, d)
    return k + (up - down) / (2 * h)


def shortest_relaxation_time_s(rho_p_kg_m3, d_m, mu_f_Pa_s, rho_f_kg_m3, law, eps_p, max_slip_m_s):
    """The shortest tau_p (relaxation_time_s) over slips 0..max_slip_m_s: at 0 and 60
    geometric steps from 1e-6 max_slip_m_s (every law here stiffens with the slip, but Di
    Felice's voidage exponent varies with Re_p, so the whole range is searched)."""
    slips = np.concatenate([[0.0], np.geomspace(1e-6, 1.0, 60) * max_slip_m_s])
    re = reynolds_number(1 - np.asarray(eps_p, float), rho_f_kg_m3, d_m, slips, mu_f_Pa_s)
    return float(np.min(relaxation_time_s(rho_p_kg_m3, d_m, mu_f_Pa_s, law, eps_p, re)))


def coupling_interval_ok(dt_coupling_s, tau_p_s):
    """None if dt_coupling_s <= min tau_p (the explicit drag relaxes the slip monotonically),
    else a warning string: the slip overshoots and oscillates, decaying up to 2 tau_p and
    growing beyond (relaxation_time_s; sim.engines.coupling refuses intervals beyond 2 tau_p)."""
    positive("coupling.dt_coupling_s", dt_coupling_s)
    tau = float(np.min(np.asarray(tau_p_s, float)))
    check_range("coupling.tau_p_s", tau, 0.0, lo_open=True, allow_inf=True)
    if dt_coupling_s <= tau:
        return None
    return (f"coupling interval dt_coupling_s={dt_coupling_s:g} exceeds the shortest particle "
            f"relaxation time tau_p={tau:g} s (ratio {dt_coupling_s / tau:.3g}): the explicit drag "
            f"overshoots and the slip oscillates, decaying up to 2 tau_p, growing beyond; "
            f"shorten the coupling interval")
