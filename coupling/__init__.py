"""Fluid-particle coupling physics, pure numpy (SPEC "Fluid-particle forces"). The families
and their defaults are declared in ``base.families``; these modules fill them:

    drag.py        DRAG_LAWS: koch_hill (default, model B), koch_hill_eq9_model_a (the paper's
                   literal Eq. 9), di_felice, wen_yu, none
    porosity.py    POROSITY_METHODS: divided (default), centre, none; fluid_fraction()
    buoyancy.py    BUOYANCY_MODELS: archimedes (default), pressure_gradient, none
    smoothing.py   SMOOTHING_MODELS: none (default), implicit_diffusion (over a length)
    mapping.BoxMesh                        points -> blockMesh cells, verify_cells()
    exchange.compute_exchange              eps_f, Ksl, Us per cell; drag, buoyancy per particle
    drag.relaxation_time_s, coupling_interval_ok
"""
from .drag import (coupling_interval_ok, drag_law, drag_per_particle, particle_drag_coefficient,
                   relaxation_time_s, reynolds_number, stokes_relaxation_time_s)
from .porosity import (DEFAULT_N_SAMPLES, CellWeights, PorosityResult, centre_weights,
                       divided_weights, fluid_fraction, particle_volumes_m3, unit_ball_samples)
from .buoyancy import mixture_density
from .mapping import BoxMesh, MappingError
from .exchange import ExchangeResult, compute_exchange

__all__ = ["coupling_interval_ok", "drag_law", "drag_per_particle", "particle_drag_coefficient",
           "relaxation_time_s", "reynolds_number", "stokes_relaxation_time_s",
           "DEFAULT_N_SAMPLES", "CellWeights", "PorosityResult", "centre_weights",
           "divided_weights", "fluid_fraction", "particle_volumes_m3", "unit_ball_samples",
           "mixture_density", "BoxMesh", "MappingError", "ExchangeResult", "compute_exchange"]
