"""The fluid description of a scene (SPEC "Fluid"): phases, mesh size and solver controls.

Every parameter carries its unit in its name and is checked on construction; a bad value raises
``base.validate.ParameterError`` naming the parameter, the value and the allowed range."""
from dataclasses import dataclass, field

from .validate import ParameterError, check_choice, check_int, check_range, positive


EPS_F_MIN = 0.05     # lower clip of the fluid volume fraction eps_f (solver and exchange)


@dataclass(frozen=True)
class Phase:
    """One incompressible Newtonian phase."""
    name: str
    rho_kg_m3: float
    mu_Pa_s: float

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"phase.name={self.name!r}: must be an identifier")
        check_range(f"{self.name}.rho_kg_m3", self.rho_kg_m3, 1e-3, 1e5)
        check_range(f"{self.name}.mu_Pa_s", self.mu_Pa_s, 1e-7, 1e3)


def _water():
    return Phase("water", 1000.0, 1.0e-3)


def _air():
    return Phase("air", 1.0, 1.48e-5)


@dataclass(frozen=True)
class FluidSpec:
    """Water and air (alpha = 1 is water), the CFD mesh and time-stepping controls.

    Defaults: SPEC "Fluid" (water 1000 kg/m3, 1e-3 Pa s; air 1 kg/m3, 1.48e-5 Pa s) and Table 1
    (cell size 0.15 m)."""
    water: Phase = field(default_factory=_water)
    air: Phase = field(default_factory=_air)
    surface_tension_N_m: float = 0.07
    cell_size_m: float = 0.15
    max_co: float = 0.5                 # Courant number limit (velocity)
    max_alpha_co: float = 0.5           # Courant number limit near the interface
    initial_delta_t_s: float = 1.0e-4
    max_delta_t_s: float = 0.01
    end_time_s: float = 5.0             # standalone runs; coupled runs go where they are told
    write_interval_s: float = 0.1
    eps_f_min: float = EPS_F_MIN
    max_velocity_m_s: float = 100.0     # |U| above this is divergence: the solver stops
    alpha_bound_tolerance: float = 1e-6  # alpha outside [-tol, 1 + tol]: the solver stops
    n_alpha_corr: int = 1               # a second explicit MULES pass undershoots alpha past the bound check
    n_alpha_subcycles: int = 1
    c_alpha: float = 1.0                # interface compression coefficient
    n_correctors: int = 3               # PISO pressure correctors per step
    n_outer_correctors: int = 1
    p_tolerance: float = 1.0e-8         # absolute tolerance of the final p_rgh solve
    p_rel_tol: float = 0.05             # relative tolerance of the p_rgh solves before the last
    alpha_tolerance: float = 1.0e-8     # absolute tolerance of the alpha solve
    u_tolerance: float = 1.0e-8         # absolute tolerance of the U solve
    n_limiter_iter: int = 3             # MULES limiter iterations
    p_solver: str = "GAMG"
    # pressure equation: "auto" (the particle form in coupled mode or with particles in the
    # start fields, interFoam's otherwise), "particle" or "interFoam" (fluid/solvers/.../pEqn.H)
    pressure_form: str = "auto"

    def __post_init__(self):
        if not isinstance(self.water, Phase) or not isinstance(self.air, Phase):
            raise ParameterError("fluid.water/fluid.air must be Phase objects")
        if self.water.name == self.air.name:
            raise ParameterError(f"fluid phases: both named {self.water.name!r}")
        check_range("fluid.surface_tension_N_m", self.surface_tension_N_m, 0.0, 1.0)
        check_range("fluid.cell_size_m", self.cell_size_m, 1e-4, 10.0)
        check_range("fluid.max_co", self.max_co, 0.0, 5.0, lo_open=True)
        check_range("fluid.max_alpha_co", self.max_alpha_co, 0.0, 1.0, lo_open=True)
        check_range("fluid.initial_delta_t_s", self.initial_delta_t_s, 0.0, 1.0, lo_open=True)
        check_range("fluid.max_delta_t_s", self.max_delta_t_s, self.initial_delta_t_s, 10.0)
        positive("fluid.end_time_s", self.end_time_s)
        positive("fluid.write_interval_s", self.write_interval_s)
        check_range("fluid.eps_f_min", self.eps_f_min, 0.0, 1.0, lo_open=True, hi_open=True)
        positive("fluid.max_velocity_m_s", self.max_velocity_m_s)
        positive("fluid.alpha_bound_tolerance", self.alpha_bound_tolerance)
        check_int("fluid.n_alpha_corr", self.n_alpha_corr, 1, 10)
        check_int("fluid.n_alpha_subcycles", self.n_alpha_subcycles, 1, 10)
        check_range("fluid.c_alpha", self.c_alpha, 0.0, 4.0)
        check_int("fluid.n_correctors", self.n_correctors, 1, 20)
        check_int("fluid.n_outer_correctors", self.n_outer_correctors, 1, 50)
        check_range("fluid.p_tolerance", self.p_tolerance, 1e-14, 1e-3)
        check_range("fluid.p_rel_tol", self.p_rel_tol, 0.0, 1.0, hi_open=True)
        check_range("fluid.alpha_tolerance", self.alpha_tolerance, 1e-14, 1e-3)
        check_range("fluid.u_tolerance", self.u_tolerance, 1e-14, 1e-3)
        check_int("fluid.n_limiter_iter", self.n_limiter_iter, 1, 20)
        check_choice("fluid.p_solver", self.p_solver, {"GAMG", "PCG"})
        check_choice("fluid.pressure_form", self.pressure_form, {"auto", "particle", "interFoam"})
