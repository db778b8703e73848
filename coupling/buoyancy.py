"""Buoyancy models (BUOYANCY_MODELS): pure functions
f(v_p_m3 (N,), rho_f_kg_m3 (N,), grad_p_Pa_m (N, 3) or None, g_m_s2 (3,)) -> F_b [N] (N, 3),
with rho_f and grad p the values that the particle sees (exchange.py interpolates them).

Model B (SPEC): the solver keeps the full rho g and carries only the drag as exchange term, so
the reaction of F_b is not sent to the fluid. That is exact for archimedes (the reaction of
-rho V_p g plus eps_f rho g is rho g); for pressure_gradient it is exact in hydrostatics
(grad p = rho g) but the reaction of the dynamic part, V_p grad(p - rho g.x), is not returned.
"""
import numpy as np

from base.families import BUOYANCY_MODELS
from base.validate import ParameterError


def mixture_density(alpha, rho_water_kg_m3, rho_air_kg_m3):
    """rho = alpha rho_w + (1 - alpha) rho_a, alpha the water fraction."""
    a = np.asarray(alpha, float)
    return a * rho_water_kg_m3 + (1 - a) * rho_air_kg_m3


@BUOYANCY_MODELS.register("archimedes")
def archimedes(v_p_m3, rho_f_kg_m3, grad_p_Pa_m, g_m_s2):
    """F_b = -rho_f V_p g (SPEC Eq. 8 with the sign restored), rho_f the mixture density."""
    w = np.asarray(v_p_m3, float) * np.asarray(rho_f_kg_m3, float)
    return -w[:, None] * np.asarray(g_m_s2, float)[None, :]


@BUOYANCY_MODELS.register("pressure_gradient")
def pressure_gradient(v_p_m3, rho_f_kg_m3, grad_p_Pa_m, g_m_s2):
    """F_b = -V_p grad p (total pressure gradient at the particle)."""
    if grad_p_Pa_m is None:
        raise ParameterError("buoyancy='pressure_gradient' needs the fluid's grad p (grad_p_Pa_m)")
    return -np.asarray(v_p_m3, float)[:, None] * np.asarray(grad_p_Pa_m, float)


@BUOYANCY_MODELS.register("none")
def no_buoyancy(v_p_m3, rho_f_kg_m3, grad_p_Pa_m, g_m_s2):
    """F_b = 0."""
    return np.zeros((np.asarray(v_p_m3).shape[0], 3))
