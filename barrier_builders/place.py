"""Put a NetData into YADE's scene: node bodies, anchors, and one bond interaction per node pair.

This is the only place where a barrier touches ``O``. Two bond laws, by name:
- ``parallel_bond`` (default): CohFrictPhys with the moment law, stiffnesses set from
  ``BondProperties`` exactly (see ``_set_parallel_bond``), native tension/shear limits as the
  fast path; ``breakage.BondBreakage`` adds the combined criterion.
- ``wire``: YADE's WireMat (Thoeni's nonlinear wire), for measured wire curves.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from base.families import BOND_LAWS
from base.validate import ParameterError, check_choice

from . import parallel_bond as pb
from .net import COMPONENTS, NetData, component_index

NODE_GROUP_MASK = 2  # bit shared by all barrier nodes; the collider skips pairs that share it
_NO_LIMIT_N = 1e30   # adhesion for components without a strength: never reached


@dataclass(frozen=True)
class PlacedNet:
    """What ``place_net`` put into the scene: body ids and, per bond, its data.

    ``bond_body_ids`` (M, 2); ``component``/``cable_id`` as in NetData; ``bond_radius_m``,
    ``sigma_c_Pa``, ``tau_c_Pa`` per bond; ``area_m2`` etc. for the stress formulae; and
    ``merged_from`` the number of NetData bonds each interaction carries (2 where a cable
    runs on a net bond: YADE allows one interaction per pair, so their stiffnesses add)."""
    net: NetData
    law: str
    body_ids: np.ndarray
    bond_body_ids: np.ndarray
    component: np.ndarray
    cable_id: np.ndarray
    bond_radius_m: np.ndarray
    sigma_c_Pa: np.ndarray
    tau_c_Pa: np.ndarray
    initial_length_m: np.ndarray
    merged_from: np.ndarray
    material_id: int = -1
    props: dict = field(default_factory=dict)

    @property
    def breakable(self):
        return bool(np.any(np.isfinite(self.sigma_c_Pa) | np.isfinite(self.tau_c_Pa)))

    @property
    def anchor_body_ids(self):
        return self.body_ids[self.net.anchored]


def _merge_coinciding(net, props):
    """One row per node pair; a pair carried by two components keeps the cable's label and
    strength scaled so the cable part breaks at its own load, and sums the stiffnesses."""
    pairs, inverse = np.unique(net.bonds, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    comp = np.empty(len(pairs), dtype=np.int8)
    cable = np.full(len(pairs), -1, dtype=np.int64)
    stiff_scale = np.zeros(len(pairs))
    count = np.bincount(inverse, minlength=len(pairs))
    # cable rows last so that they win the label
    order = np.argsort(net.bond_component == component_index("cable"), kind="stable")
    for k in order:
        row = inverse[k]
        comp[row] = net.bond_component[k]
        cable[row] = net.cable_id[k]
    for k in range(len(net.bonds)):
        row = inverse[k]
        stiff_scale[row] += _k_n_A(props[COMPONENTS[net.bond_component[k]]], net.node_radius_m)
    own = np.array([_k_n_A(props[COMPONENTS[c]], net.node_radius_m) for c in comp])
    return pairs, comp, cable, stiff_scale / own, count


def _k_n_A(props, node_radius_m):
    return pb.stiffnesses(props, pb.bond_radius(props, node_radius_m, node_radius_m))[0]


def _set_parallel_bond(phys, geom, props, radius_a, radius_b, length_m, stiffness_scale):
    """Stiffnesses and limits of Eqs. 15-23 on a CohFrictPhys.

    YADE's ScGeom measures the shear increment at the spheres' surfaces, so for a bond of
    length L between spheres of radii Ra, Rb its shear displacement is (Ra + Rb) / L times
    the relative displacement at the bond's mid-point that Eq. 17 means; ks is divided by
    that ratio so that F_s = k_s A dU_s exactly (tests/test_bond_law.py measures it)."""
    r = float(pb.bond_radius(props, radius_a, radius_b))
    k_n, k_s, k_bend, k_twist = pb.stiffnesses(props, r)
    area = math.pi * r * r
    phys.kn = stiffness_scale * k_n
    phys.ks = stiffness_scale * k_s * length_m / (radius_a + radius_b)
    phys.kr = stiffness_scale * k_bend
    phys.ktw = stiffness_scale * k_twist
    phys.unp = geom.penetrationDepth          # zero force at the initial length
    phys.normalAdhesion = stiffness_scale * props.sigma_c_Pa * area if math.isfinite(props.sigma_c_Pa) else _NO_LIMIT_N
    phys.shearAdhesion = stiffness_scale * props.tau_c_Pa * area if math.isfinite(props.tau_c_Pa) else _NO_LIMIT_N
    phys.cohesionDisablesFriction = True       # Eq. 22: shear limit tau_c A, no F_n tan(phi) term
    phys.cohesionBroken = False
    phys.initCohesion = False
    phys.fragile = True
    phys.momentRotationLaw = True
    phys.maxRollPl = -1.0                      # elastic bending and twist: no plastic cap
    phys.maxTwistPl = -1.0
    return r


def node_material(young_Pa, poisson, density_kg_m3, friction_coefficient, law="parallel_bond",
                  wire_strain_stress=None, wire_diameter_m=None, label="barrier_node"):
    """The nodes' material: CohFrictMat for parallel bonds, WireMat for the wire law.

    ``young_Pa``/``poisson`` are for debris-node contacts (SPEC: 5 MPa, 0.3); bonds get their
    stiffness from BondProperties, not from the material."""
    from yade.wrapper import CohFrictMat, WireMat
    check_choice("bond_law", law, BOND_LAWS)
    phi = math.atan(friction_coefficient)
    if law == "parallel_bond":
        return CohFrictMat(young=young_Pa, poisson=poisson, density=density_kg_m3,
                           frictionAngle=phi, isCohesive=True, momentRotationLaw=True,
                           fragile=True, normalCohesion=-1, shearCohesion=-1, label=label)
    if not wire_strain_stress or not wire_diameter_m:
        raise ParameterError("bond_law='wire' needs wire_strain_stress [(strain, stress_Pa), ...] "
                             "and wire_diameter_m")
    return WireMat(young=young_Pa, poisson=poisson, density=density_kg_m3, frictionAngle=phi,
                   diameter=wire_diameter_m, type=1,
                   strainStressValues=[tuple(p) for p in wire_strain_stress], label=label)


def place_net(net, props_by_component, material, law="parallel_bond"):
    """Create the net's bodies and bonds in ``O``; return the PlacedNet record.

    ``props_by_component`` maps each component name present in the net to BondProperties;
    ``material`` is a material object or the id of one already in ``O.materials``."""
    from yade import O, utils
    check_choice("bond_law", law, BOND_LAWS)
    present = {COMPONENTS[c] for c in np.unique(net.bond_component)}
    missing = present - set(props_by_component)
    if missing:
        raise ParameterError(f"props_by_component lacks {sorted(missing)}; the net has {sorted(present)}")
    if not isinstance(material, int):
        material = O.materials.append(material)
    radius = net.node_radius_m
    body_ids = np.array(O.bodies.append([
        utils.sphere(tuple(p), radius, material=material, fixed=bool(fix), mask=NODE_GROUP_MASK | 1)
        for p, fix in zip(net.nodes, net.anchored)]), dtype=np.int64)
    for bid in body_ids[net.anchored]:
        O.bodies[int(bid)].state.blockedDOFs = "xyzXYZ"

    pairs, comp, cable, scale, count = _merge_coinciding(net, props_by_component)
    bond_body_ids = body_ids[pairs]
    bond_radius = np.empty(len(pairs))
    sigma_c = np.empty(len(pairs))
    tau_c = np.empty(len(pairs))
    lengths = np.linalg.norm(net.nodes[pairs[:, 1]] - net.nodes[pairs[:, 0]], axis=1)
    for k, (a, b) in enumerate(bond_body_ids):
        props = props_by_component[COMPONENTS[comp[k]]]
        inter = utils.createInteraction(int(a), int(b))
        sigma_c[k] = props.sigma_c_Pa * scale[k]
        tau_c[k] = props.tau_c_Pa * scale[k]
        if law == "parallel_bond":
            bond_radius[k] = _set_parallel_bond(inter.phys, inter.geom, props, radius, radius,
                                                lengths[k], scale[k])
        else:
            inter.phys.isLinked = True
            bond_radius[k] = radius
    return PlacedNet(net=net, law=law, body_ids=body_ids, bond_body_ids=bond_body_ids,
                     component=comp, cable_id=cable, bond_radius_m=bond_radius,
                     sigma_c_Pa=sigma_c, tau_c_Pa=tau_c,
                     initial_length_m=lengths, merged_from=count, material_id=material,
                     props=dict(props_by_component))
