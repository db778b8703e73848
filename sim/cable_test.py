"""The Group III static load test (SPEC "What the studies measure", Figs. 10-11).

A hexagonal net with 6 horizontal cables 1 m apart, its two lateral short edges fixed; nine
equally spaced points of one cable carry 700 N each out of the net's plane (+x); no debris,
no fluid. Mesh bonds 2e10, cables 8e11 (per unit area, SPEC "Units"), unbreakable: the scene
gets no breakage check. The paper does not give the net's size: 10 m wide by 7 m high here
(cables at 1, 2, ..., 6 m), so the lateral edges (7 m) are the short ones, as in Fig. 10.
Run to rest by dynamic relaxation (``RunControl.relaxation``).
"""
import math

import numpy as np

from barrier_builders.barrier_types import barrier_net
from barrier_builders.net import cable_id_of_paper_number
from base.constants import STANDARD_GRAVITY_M_S2
from base.materials import BondProperties
from base.scene import Barrier, Outputs, PointLoad, RunControl, Scene
from base.validate import check_choice, check_int, positive

from .reporters import Reporter

DEFAULTS = dict(preset="quick", loaded_cable=3, load_per_point_N=700.0, load_points=9,
                net_width_m=10.0, net_height_m=7.0, d1_m=0.1, d2_m=0.2,
                mesh_k_n_per_area_N_m3=2e10, cable_k_n_per_area_N_m3=8e11,
                unbalanced_ratio=1e-4, max_steps=400000, out_dir=".")
# Presets: mesh spacing. "paper" is the paper's d1 = 0.02 m, d2 = 0.04 m (about 90,000
# nodes here: hours); "quick" (about 3,600 nodes) and "test" (about 300) are coarser meshes of
# the same net; the bond radius, hence the cables' stiffness, stays that of a 0.01 m node.
PRESETS = {"paper": dict(d1_m=0.02, d2_m=0.04),
           "quick": dict(d1_m=0.1, d2_m=0.2),
           "test": dict(d1_m=0.25, d2_m=0.5, unbalanced_ratio=1e-3, max_steps=60000)}
CABLE_COUNT = 6


def scene_from_params(p):
    check_int("loaded_cable", p["loaded_cable"], 1, CABLE_COUNT)
    check_int("load_points", p["load_points"], lo=1)
    positive("load_per_point_N", p["load_per_point_N"])
    check_choice("preset", p["preset"], PRESETS)
    check_int("max_steps", p["max_steps"], lo=1)
    mesh = BondProperties(k_n_per_area_N_m3=p["mesh_k_n_per_area_N_m3"], sigma_c_Pa=math.inf,
                          tau_c_Pa=math.inf)
    cable = BondProperties(k_n_per_area_N_m3=p["cable_k_n_per_area_N_m3"], sigma_c_Pa=math.inf,
                           tau_c_Pa=math.inf)
    barrier = Barrier(barrier_type="group_III",
                      net_params=(("width_m", p["net_width_m"]), ("height_m", p["net_height_m"]),
                                  ("d1_m", p["d1_m"]), ("d2_m", p["d2_m"]), ("x0_m", 0.0)),
                      single_wire=mesh, double_twist=mesh, cable=cable)
    net = barrier_net(barrier)
    cable_id = cable_id_of_paper_number(p["loaded_cable"])
    nodes = np.unique(net.bonds[net.cable_id == cable_id])
    y = float(net.nodes[nodes[0], 1])
    z0, z1 = net.nodes[nodes, 2].min(), net.nodes[nodes, 2].max()
    z = z0 + (z1 - z0) * np.arange(1, p["load_points"] + 1) / (p["load_points"] + 1)
    load = PointLoad(points_m=tuple((0.0, y, float(zk)) for zk in z),
                     force_N=(float(p["load_per_point_N"]), 0.0, 0.0))
    name = f"cable_load_test_cable{p['loaded_cable']}"
    return Scene(name=name, gravity_m_s2=(0.0, -STANDARD_GRAVITY_M_S2, 0.0), barrier=barrier, point_loads=(load,),
                 outputs=Outputs(h5_path=f"{p['out_dir']}/{name}.h5", report_interval_s=1e3),
                 run=RunControl(end_time_s=1e8, dt_safety=0.9, relaxation="mass_scaled",
                                static_unbalanced_ratio=p["unbalanced_ratio"],
                                static_check_interval_steps=200))


def cable_profiles(placed, positions_m):
    """Per cable (paper No. 1..): z of its nodes and their out-of-plane displacement x."""
    net = placed.net
    out = {}
    for cable in range(net.cable_count):
        nodes = np.unique(net.bonds[net.cable_id == cable])
        nodes = nodes[np.argsort(net.nodes[nodes, 2])]
        out[cable + 1] = (net.nodes[nodes, 2], positions_m[nodes, 0] - net.nodes[nodes, 0])
    return out


def write_profiles(writer, placed, positions_m):
    """Each cable's displacement profile, and normalised as in Fig. 11: (x - x_min) /
    (x_max - x_min) over all cables, x the out-of-plane coordinate."""
    profiles = cable_profiles(placed, positions_m)
    x_all = np.concatenate([u for _, u in profiles.values()])
    x_min, x_max = float(x_all.min()), float(x_all.max())
    span = x_max - x_min if x_max > x_min else 1.0
    for number, (z, u) in profiles.items():
        writer.write_array(f"cables/cable_{number}/z_m", z, "m")
        writer.write_array(f"cables/cable_{number}/displacement_x_m", u, "m")
        writer.write_array(f"cables/cable_{number}/normalised_x", (u - x_min) / span, "1",
                           definition="(x - x_min) / (x_max - x_min), all cables")
    return profiles


class CableProfileReporter(Reporter):
    """At the end of the run, every cable's out-of-plane displacement profile."""
    name = "cable_profiles"
    needs = ("node_positions_m", "placed")

    def report(self, state, writer):
        """Profiles are an end-of-run result only."""

    def finish(self, state, writer):
        write_profiles(writer, state.placed, state.node_positions_m)
