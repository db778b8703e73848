"""Case writer and FluidSpec: validation, geometry, boundary kinds, and the cell order that the
coupling relies on, checked against OpenFOAM's own cell centres (Debian's postProcess)."""

import numpy as np
import pytest

from base.fluid import FluidSpec, Phase
from base.geometry import Channel
from base.validate import ParameterError
from fluid import write_box_case, write_channel_case
from fluid.case import Patch
from fluid.fractions import box_fraction, plane_fraction
from fluid.foam import run_foam
from fluid.testing import read_field


def test_fluid_spec_defaults_and_validation():
    f = FluidSpec()
    assert (f.water.rho_kg_m3, f.water.mu_Pa_s) == (1000.0, 1e-3)
    assert (f.air.rho_kg_m3, f.air.mu_Pa_s) == (1.0, 1.48e-5)
    assert f.cell_size_m == 0.15
    with pytest.raises(ParameterError, match=r"fluid.cell_size_m=-0.1.*range"):
        FluidSpec(cell_size_m=-0.1)
    with pytest.raises(ParameterError, match=r"fluid.max_alpha_co=2"):
        FluidSpec(max_alpha_co=2)
    with pytest.raises(ParameterError, match=r"fluid.eps_f_min=0"):
        FluidSpec(eps_f_min=0)
    with pytest.raises(ParameterError, match=r"water.rho_kg_m3=-1"):
        Phase("water", -1, 1e-3)
    with pytest.raises(ParameterError, match=r"fluid.p_solver"):
        FluidSpec(p_solver="ICCG")
    with pytest.raises(ParameterError, match=r"fluid phases"):
        FluidSpec(air=Phase("water", 1, 1e-5))


def test_exact_fractions():
    size, n = (1.0, 1.0, 1.0), (4, 4, 1)
    f = box_fraction(size, n, ((0, 0.3), (0, 0.55), (0, 1)))
    assert f.sum() * (1 / 16) == pytest.approx(0.3 * 0.55, rel=1e-12)
    # half-space below the diagonal y = x: half the area, cell (0, 0) half full
    g = plane_fraction(size, n, (0.5, 0.5, 0.0), (-1.0, 1.0, 0.0))
    assert g.sum() / 16 == pytest.approx(0.5, rel=1e-12)
    assert g[0] == pytest.approx(0.5)
    with pytest.raises(ParameterError):
        plane_fraction(size, n, (0.5, 0.5, 0.5), (0, 1, 1))


def test_channel_case(tmp_path):
    ch = Channel()
    fluid = FluidSpec()
    fc = write_channel_case(tmp_path / "ch", ch, fluid)
    assert fc.n_cells_xyz == (60, 13, 8)        # 9 x 2 x 1.2 m at 0.15 m
    assert (tmp_path / "ch" / "case.foam").exists()
    # gravity from the scene object, nothing typed twice
    gtxt = (tmp_path / "ch" / "constant" / "g").read_text()
    gx, gy, gz = ch.gravity_m_s2()
    assert f"({gx:.12g} {gy:.12g} {gz:.12g})" in gtxt
    tp = (tmp_path / "ch" / "constant" / "transportProperties").read_text()
    assert "rho             1000;" in tp and "nu              1e-06;" in tp
    # boundaries per SPEC "Frame"
    u = (tmp_path / "ch" / "0" / "U").read_text()
    prgh = (tmp_path / "ch" / "0" / "p_rgh").read_text()
    for name in ("bed", "upstream", "side_z0", "side_zW"):
        assert f"{name}\n    {{\n        type noSlip;" in u
    assert "atmosphere\n    {\n        type totalPressure;" in prgh
    assert "atmosphere\n    {\n        type pressureInletOutletVelocity;" in u
    # initial water = the debris block, exactly
    a = read_field(tmp_path / "ch" / "0" / "alpha.water", fc.n_cells)
    vol = (a * fc.cell_volumes()).sum()
    assert vol == pytest.approx(ch.block_length_m * ch.block_height_m * ch.width_m, rel=1e-12)
    # the cell order the coupling relies on, against OpenFOAM's own centres
    run_foam(["postProcess", "-funcs", "(writeCellCentres writeCellVolumes)", "-time", "0"],
             fc.path)
    C = read_field(tmp_path / "ch" / "0" / "C", fc.n_cells)
    assert np.abs(C - fc.cell_centres()).max() < 1e-9
    V = read_field(tmp_path / "ch" / "0" / "V", fc.n_cells)
    assert np.allclose(V, fc.cell_volumes(), rtol=1e-9)
    # point -> cell lookup
    ids = fc.cell_of(fc.cell_centres()[[0, 100, 6239]])
    assert list(ids) == [0, 100, 6239]
    assert fc.cell_of([[-1.0, 0.1, 0.1]])[0] == -1


def test_box_case_fields_and_errors(tmp_path):
    n = (3, 2, 1)
    fc = write_box_case(tmp_path / "b", (0.3, 0.2, 0.1), n, (0, -9.81, 0),
                        patches={"zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")},
                        epsf=np.linspace(0.5, 1, 6), Ksl=10.0, run_blockmesh=False)
    e = read_field(tmp_path / "b" / "0" / "epsf", 6)
    assert np.allclose(e, np.linspace(0.5, 1, 6))
    assert "uniform 10;" in (tmp_path / "b" / "0" / "Ksl").read_text()
    with pytest.raises(ParameterError, match="epsf"):
        write_box_case(tmp_path / "c", (1, 1, 1), (1, 1, 1), (0, -9.81, 0), epsf=1.5,
                       run_blockmesh=False)
    with pytest.raises(ParameterError, match="kind"):
        Patch("x", "porous")


def test_missing_solver_skips_locally_and_fails_in_ci(tmp_path, monkeypatch):
    import _pytest.outcomes as outcomes
    from fluid.testing import require_solver
    monkeypatch.setenv("DEBRISFLOW_CACHE", str(tmp_path / "no-cache"))
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(outcomes.Skipped):
        require_solver()
    monkeypatch.setenv("CI", "true")
    with pytest.raises(outcomes.Failed, match="CI is set"):
        require_solver()


def test_restart_takes_the_time_name_the_solver_wrote(tmp_path):
    """The solver lengthens its time names as its steps shrink against the time (10 digits in
    controlDict, 12 written at t = 1.2): the restart sets the precision that names the saved
    directory, so the restarted solver finds it; later directories go."""
    from fluid.case import restart_case
    (tmp_path / "system").mkdir()
    (tmp_path / "system" / "controlDict").write_text(
        "startFrom       startTime;\ntimePrecision   10;\nwritePrecision  12;\n")
    t_saved = 1.2005001555900
    for name in ("0", "1.0999255663", f"{t_saved:.12g}", "1.30050015559"):
        (tmp_path / name).mkdir()
    assert f"{t_saved:.10g}" != f"{t_saved:.12g}"
    assert restart_case(tmp_path, t_saved) == pytest.approx(t_saved, rel=1e-15)
    text = (tmp_path / "system" / "controlDict").read_text()
    assert "timePrecision   12;" in text and "startFrom       latestTime;" in text
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "system") == ["0", "1.0999255663", "1.20050015559"]
