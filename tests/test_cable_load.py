"""Tier 2: the Group III static load test at the ``test`` preset (coarse mesh of the same
net). Checks what the physics fixes whatever the mesh: the loaded cable deflects most, the
profiles are symmetric about the centre line (the net, its anchors and the nine load points
are), the deflection is out of plane (+x, the load's direction), and the mesh-scaled
relaxation step keeps the 8e11 cables stable (the run reaches rest without blowing up)."""
import h5py
import numpy as np
import pytest

pytest.importorskip("yade")

from sim import cable_test
from sim.build import build, default_reporters
from sim.run import run


@pytest.mark.parametrize("loaded_cable", [2])
def test_group_iii_loaded_cable_deflects_most_and_symmetrically(tmp_path, loaded_cable):
    params = dict(cable_test.DEFAULTS, **cable_test.PRESETS["test"], loaded_cable=loaded_cable,
                  out_dir=str(tmp_path))
    scene = cable_test.scene_from_params(params)
    built = build(scene, reporters=default_reporters(scene) + [cable_test.CableProfileReporter(1e3)])
    run(built, progress=False)
    assert built.static_reached
    with h5py.File(scene.outputs.h5_path) as f:
        peaks = {}
        for number in range(1, cable_test.CABLE_COUNT + 1):
            g = f[f"cables/cable_{number}"]
            z, u = g["z_m"][:], g["displacement_x_m"][:]
            assert g["displacement_x_m"].attrs["units"] == "m"
            assert np.all(np.isfinite(u))
            centre = 0.5 * (z.min() + z.max())
            np.testing.assert_allclose(z - centre, -(z[::-1] - centre), atol=1e-9)
            # symmetric to the relaxation's residual: 1 % of the largest deflection
            assert np.max(np.abs(u - u[::-1])) < 0.01 * np.max(np.abs(u)) + 1e-9
            peaks[number] = u.max()
        assert max(peaks, key=peaks.get) == loaded_cable
        assert peaks[loaded_cable] > 0
