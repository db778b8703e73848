"""Tier 2: a quiet bed (issue 16, ``sim.quiet_bed``): grains settled on a closed tank's floor
under 0.15 m of still water, free to creep, 0.15 m cells (the presets'). At every exchange the
water fraction stays in [0, 1] (the solver stops past 1e-6), the water volume stays what it
was, the grains' net vertical fluid force is Archimedes' within 1 %, and the pore pressure
(p_rgh over the wet cells, uniform in still water) stays within 2 % of rho g h: with the
default porosity and smoothing, and with the fields smoothed over a cell. The other porosity
methods' figures are bench/quiet_bed.py's (`divided`: a sample of a big grain crossing a face
steps a cell's eps_f, and the water's inertia answers with a pressure pulse of a few %)."""
import os

import pytest

pytest.importorskip("yade")

import fluid
from base.scene import Coupling
from sim import quiet_bed

if not fluid.solver_built():
    pytestmark = pytest.mark.skipif(not os.environ.get("CI"), reason="solver not built (make setup)")

COUPLINGS = {"default": Coupling(),
             "smoothed_one_cell": Coupling(smoothing="implicit_diffusion", smoothing_length_m=0.15)}


@pytest.mark.parametrize("name", list(COUPLINGS))
def test_a_bed_under_still_water_keeps_its_pressure_alpha_water_and_archimedes(tmp_path, name):
    scene = quiet_bed.wet_scene(quiet_bed.settled_bed(), tmp_path / "bed.h5", COUPLINGS[name])
    worst = quiet_bed.run(scene)
    print(f"\nquiet bed, {name}: {worst}")
    assert worst["error"] is None
    assert worst["exchanges"] > 100
    assert worst["alpha"] <= scene.fluid.alpha_bound_tolerance
    assert worst["water"] < 1e-9
    assert worst["archimedes"] < 0.01
    assert worst["pressure"] <= 0.02

