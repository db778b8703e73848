"""What the bodies are made of: contact materials (SPEC "DEM"), the barrier nodes, and the
bond properties of the net's components (SPEC "Parallel bonds")."""
from dataclasses import dataclass

from .constants import GRAIN_DENSITY_KG_M3
from .validate import check_range, non_negative, positive


@dataclass(frozen=True)
class ContactMaterial:
    """A material that touches debris: density, Hertz elastic constants, restitution
    against debris, Coulomb friction coefficient."""
    density_kg_m3: float = GRAIN_DENSITY_KG_M3
    young_Pa: float = 70e9
    poisson: float = 0.3
    restitution: float = 0.7
    friction_coefficient: float = 0.7

    def __post_init__(self):
        positive("density_kg_m3", self.density_kg_m3)
        positive("young_Pa", self.young_Pa)
        check_range("poisson", self.poisson, -1.0, 0.5, lo_open=True)
        check_range("restitution", self.restitution, 0.0, 1.0, lo_open=True)
        non_negative("friction_coefficient", self.friction_coefficient)


DEBRIS = ContactMaterial()
WALL = ContactMaterial(density_kg_m3=GRAIN_DENSITY_KG_M3, young_Pa=700e9)


@dataclass(frozen=True)
class NodeMaterial(ContactMaterial):
    """Barrier nodes (SPEC "DEM"): spheres of 0.01 m with the wire's mass lumped on them; the
    contact constants are for debris-node contacts only (nodes touch nothing else)."""
    radius_m: float = 0.005
    density_kg_m3: float = 5300.0
    young_Pa: float = 5e6
    restitution: float = 0.3

    def __post_init__(self):
        super().__post_init__()
        positive("node.radius_m", self.radius_m)


@dataclass(frozen=True)
class BondProperties:
    """Stiffness and strength of one barrier component (single wire, double twist, cable).

    Give the stiffness either per unit area (``k_n_per_area_N_m3``, the paper's Table 1/3
    values) or as a bond's total axial stiffness (``k_n_total_N_m`` = k_n A); the shear
    stiffness is ``shear_to_normal`` times the normal one (1 in the paper). Strengths are
    stresses in Pa; ``math.inf`` makes the component unbreakable, so no check is run for it."""
    k_n_per_area_N_m3: float = 2e8
    k_n_total_N_m: float = 0.0
    shear_to_normal: float = 1.0
    sigma_c_Pa: float = 1e8
    tau_c_Pa: float = 1e8
    radius_multiplier: float = 1.0

    def __post_init__(self):
        if self.k_n_total_N_m:
            positive("k_n_total_N_m", self.k_n_total_N_m)
        else:
            positive("k_n_per_area_N_m3", self.k_n_per_area_N_m3)
        positive("shear_to_normal", self.shear_to_normal)
        check_range("sigma_c_Pa", self.sigma_c_Pa, lo=0.0, lo_open=True, allow_inf=True)
        check_range("tau_c_Pa", self.tau_c_Pa, lo=0.0, lo_open=True, allow_inf=True)
        check_range("radius_multiplier", self.radius_multiplier, lo=0.0, hi=1.0, lo_open=True)

    def scaled(self, factor):
        """The same component with stiffness and strength times ``factor`` (double twist = 2x)."""
        return BondProperties(self.k_n_per_area_N_m3 * factor, self.k_n_total_N_m * factor,
                              self.shear_to_normal, self.sigma_c_Pa * factor,
                              self.tau_c_Pa * factor, self.radius_multiplier)
