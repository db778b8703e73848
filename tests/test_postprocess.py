"""Tier 0 (no YADE): the post-processing commands on small synthetic run files with the
layout of ``sim/output.py``: every figure is written for a full barrier run, a run without
barrier and a static net test only lose the figures they have no data for, and the ParaView
export parses back to the snapshot's grains, nodes, bonds and forces."""
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from studies.export_vtk import export_vtk
from studies.plot_run import centre_column, plot_run

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMPONENTS = ["single_wire", "double_twist", "cable"]
ALL_FIGURES = ["impact_force", "mean_velocity", "tensile_force", "net_deformation", "retained_mass",
               "component_forces", "max_bond_force"]
ROWS, NODE_ROWS, NODE_COLS = 12, 4, 5


def _series(f, group, name, values, units):
    a = np.asarray(values, dtype=float)
    ds = f.create_dataset(f"series/{group}/{name}", data=a.reshape(len(a), -1))
    ds.attrs["units"] = units


def _net():
    """A 4 x 5 grid in the plane x = 1 (y up, z across), bonds along rows and columns."""
    row, col = np.meshgrid(np.arange(NODE_ROWS), np.arange(NODE_COLS), indexing="ij")
    row, col = row.ravel(), col.ravel()
    nodes = np.column_stack([np.ones(row.size), 0.1 * row, 0.05 * col])
    ij = np.arange(row.size).reshape(NODE_ROWS, NODE_COLS)
    bonds = np.vstack([np.column_stack([ij[:, :-1].ravel(), ij[:, 1:].ravel()]),
                       np.column_stack([ij[:-1, :].ravel(), ij[1:, :].ravel()])])
    return nodes, row, col, bonds


def make_run(path, barrier=True, debris=True, cables=2, snapshots=2, ragged=False, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.01, 0.12, ROWS)
    nodes, row, col, bonds = _net()
    with h5py.File(path, "w") as f:
        f.attrs["scene"] = json.dumps({"name": os.path.splitext(os.path.basename(path))[0]})
        f.attrs["dt_s"] = 1e-5
        f.attrs["steps"] = 12000
        f.attrs["wall_time_s"] = 1.0
        f.attrs["version_python"] = "3"
        if debris:
            m0 = 10.0
            retained = np.linspace(0, 6, ROWS)
            _series(f, "debris", "time_s", t, "s")
            _series(f, "debris", "retained_mass_kg", retained, "kg")
            _series(f, "debris", "in_flight_mass_kg", m0 - retained - 1, "kg")
            _series(f, "debris", "passed_mass_kg", np.ones(ROWS), "kg")
            _series(f, "debris", "retained_fraction", retained / m0, "1")
            _series(f, "debris", "mean_velocity_x_m_s", 2 - 10 * t, "m/s")
            _series(f, "debris", "mean_velocity_y_m_s", -1 + 5 * t, "m/s")
            _series(f, "debris", "max_speed_m_s", 3 - 10 * t, "m/s")
            _series(f, "debris", "kinetic_energy_J", 20 * (1 - t), "J")
            f["series/debris"].attrs["initial_mass_kg"] = m0
            f["series/debris"].attrs["F_T_N"] = m0 * 9.81 * np.sin(np.radians(35))
            _series(f, "energy", "time_s", t, "s")
            _series(f, "energy", "kinetic_energy_J", 20 * (1 - t), "J")
        if barrier:
            _series(f, "impact", "time_s", t, "s")
            _series(f, "impact", "impact_force_N", 100 * np.sin(30 * t) ** 2, "N")
            _series(f, "impact", "resultant_N", rng.normal(size=(ROWS, 3)), "N")
            _series(f, "impact", "loaded_nodes", np.arange(ROWS), "1")
            _series(f, "bonds", "time_s", t, "s")
            _series(f, "bonds", "total_tensile_force_N", 50 * t, "N")
            _series(f, "bonds", "total_force_N", 60 * t, "N")
            for c in COMPONENTS[:2]:
                _series(f, "bonds", f"total_force_{c}_N", 30 * t, "N")
                _series(f, "bonds", f"mean_force_per_bond_{c}_N", 3 * t, "N")
            for k in range(cables):
                _series(f, "bonds", f"cable_{k + 1}_force_N", (k + 1) * 10 * t, "N")
            _series(f, "bonds", "max_bond_force_N", 20 * t, "N")
            _series(f, "bonds", "max_bond_component", np.arange(ROWS) % 2, "index into attrs['components']")
            _series(f, "bonds", "max_bond_position_m", rng.random((ROWS, 3)), "m")
            _series(f, "bonds", "broken_bonds", np.arange(ROWS) // 5, "1")
            f["series/bonds"].attrs["components"] = ",".join(COMPONENTS)
            _series(f, "net", "time_s", t, "s")
            _series(f, "net", "max_elongation_x_m", 0.1 * t, "m")
            _series(f, "net", "max_displacement_m", 0.12 * t, "m")
            _series(f, "anchors", "time_s", t, "s")
            _series(f, "anchors", "reaction_N", rng.normal(size=(ROWS, 3)), "N")
            final = nodes.copy()
            final[:, 0] += 0.01 * np.sin(np.pi * final[:, 1] / final[:, 1].max())
            for name, a, units in (("node_initial_positions_m", nodes, "m"), ("node_positions_m", final, "m"),
                                   ("node_row", row, "1"), ("node_col", col, "half horizontal spacings")):
                f.create_dataset(f"final/{name}", data=a).attrs["units"] = units
            fields = "time_s,iter,bond,component,cable_id,x_m,y_m,z_m,criterion,sigma_Pa,tau_Pa"
            log = np.array([[0.05, 5000, 3, 0, -1, 1, 0.1, 0.05, 0, 1e8, 0],
                            [0.09, 9000, 7, 1, -1, 1, 0.2, 0.10, 1, 0, 2e8]])
            ds = f.create_dataset("tables/break_log", data=log)
            ds.attrs["fields"], ds.attrs["criteria"] = fields, "sigma_max,tau_max,tension_native,shear_native"
            ds.attrs["units"] = "see fields"
        if ragged:   # a run killed between two appends of one report
            for group in f["series"].values():
                ds = group["time_s"]
                data = np.vstack([ds[()], ds[-1:] + 0.01])
                del group["time_s"]
                group.create_dataset("time_s", data=data).attrs["units"] = "s"
        truth = []
        for k in range(snapshots):
            base = f"snapshots/{k:05d}"
            snap = {"time_s": 0.05 * (k + 1)}
            if debris:
                n = 6 + k
                snap["pos"] = rng.random((n, 3))
                snap["radius"] = rng.choice([0.02, 0.04], n)
                snap["vel"] = rng.normal(size=(n, 3))
                f.create_dataset(f"{base}/grain_positions_m", data=snap["pos"]).attrs.update(
                    {"units": "m", "time_s": snap["time_s"]})
                f.create_dataset(f"{base}/grain_radii_m", data=snap["radius"]).attrs["units"] = "m"
                f.create_dataset(f"{base}/grain_velocities_m_s", data=snap["vel"]).attrs["units"] = "m/s"
            if barrier:
                intact = bonds[k:]            # bond 0 .. k-1 broken by snapshot k
                snap["nodes"] = nodes + 0.001 * k
                snap["bonds"] = intact
                snap["force"] = rng.random(len(intact)) * 100
                f.create_dataset(f"{base}/node_positions_m", data=snap["nodes"]).attrs.update(
                    {"units": "m", **({} if debris else {"time_s": snap["time_s"]})})
                f.create_dataset(f"{base}/bond_nodes", data=intact).attrs["units"] = "1"
                f.create_dataset(f"{base}/bond_force_N", data=snap["force"]).attrs["units"] = "N"
            truth.append(snap)
    return truth


def _png_ok(path):
    with open(path, "rb") as fh:
        head = fh.read(8)
    return head == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 1000


def _read_vtp(path):
    piece = ET.parse(path).getroot().find("PolyData/Piece")

    def arrays(tag):
        node = piece.find(tag)
        out = {}
        for da in (node if node is not None else []):
            values = np.array((da.text or "").split(), dtype=float)
            comps = int(da.get("NumberOfComponents", "1"))
            out[da.get("Name")] = values.reshape(-1, comps) if comps > 1 else values
        return out

    return {"n_points": int(piece.get("NumberOfPoints")), "n_verts": int(piece.get("NumberOfVerts")),
            "n_lines": int(piece.get("NumberOfLines")), "points": arrays("Points")[None],
            "point_data": arrays("PointData"), "cell_data": arrays("CellData"),
            "verts": arrays("Verts"), "lines": arrays("Lines")}


def _cli(module, *args):
    env = dict(os.environ, PYTHONPATH=REPO, MPLBACKEND="Agg")
    return subprocess.run(["/usr/bin/python3", "-m", module, *map(str, args)], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=300)


def test_full_run_every_figure(tmp_path):
    h5 = tmp_path / "full.h5"
    make_run(h5)
    skipped = []
    paths = plot_run(str(h5), str(tmp_path / "png"), skipped=skipped)
    assert skipped == []
    assert [os.path.basename(p) for p in paths] == [f"full_{k}.png" for k in ALL_FIGURES]
    assert all(_png_ok(p) for p in paths)


def test_plot_cli_default_out_dir(tmp_path):
    h5 = tmp_path / "cli.h5"
    make_run(h5, cables=0)
    res = _cli("studies.plot_run", h5)
    assert res.returncode == 0, res.stderr
    printed = res.stdout.split()
    assert len(printed) == len(ALL_FIGURES)
    assert all(p.startswith(str(tmp_path / "cli_plots")) and _png_ok(p) for p in printed)


def test_run_without_barrier_still_plots(tmp_path):
    h5 = tmp_path / "open.h5"
    make_run(h5, barrier=False)
    skipped = []
    paths = plot_run(str(h5), str(tmp_path), skipped=skipped)
    names = [os.path.basename(p)[len("open_"):-4] for p in paths]
    assert names == ["mean_velocity", "retained_mass"]
    assert all(_png_ok(p) for p in paths)
    assert sorted(k for k, _ in skipped) == sorted(set(ALL_FIGURES) - set(names))
    res = _cli("studies.plot_run", h5, tmp_path / "cli")
    assert res.returncode == 0 and "skipped impact_force" in res.stderr


def test_static_net_without_debris_still_plots(tmp_path):
    h5 = tmp_path / "static.h5"
    make_run(h5, debris=False)
    skipped = []
    paths = plot_run(str(h5), str(tmp_path), skipped=skipped)
    names = {os.path.basename(p)[len("static_"):-4] for p in paths}
    assert names == set(ALL_FIGURES) - {"mean_velocity", "retained_mass"}
    assert all(_png_ok(p) for p in paths)


def test_ragged_series_of_a_killed_run(tmp_path):
    h5 = tmp_path / "killed.h5"
    make_run(h5, ragged=True)
    skipped = []
    assert len(plot_run(str(h5), str(tmp_path), skipped=skipped)) == len(ALL_FIGURES) and not skipped


def test_centre_column_is_the_middle_one_ordered_by_height():
    nodes, row, col, _ = _net()
    idx, centre = centre_column({"node_initial_positions_m": nodes, "node_positions_m": nodes,
                                 "node_col": col})
    assert centre == 2
    assert np.all(col[idx] == 2) and np.all(np.diff(nodes[idx, 1]) > 0) and len(idx) == NODE_ROWS
    assert centre_column({"node_col": col}) is None


def test_vtk_export_parses_back(tmp_path):
    h5 = tmp_path / "run.h5"
    truth = make_run(h5, snapshots=3)
    out = tmp_path / "vtk"
    res = _cli("studies.export_vtk", h5, out)
    assert res.returncode == 0, res.stderr
    nodes0 = _net()[0]
    for k, snap in enumerate(truth):
        g = _read_vtp(out / f"run_grains_{k:05d}.vtp")
        n = len(snap["pos"])
        assert g["n_points"] == n == g["n_verts"] and g["n_lines"] == 0
        np.testing.assert_allclose(g["points"], snap["pos"], rtol=1e-9)
        np.testing.assert_allclose(g["point_data"]["radius"], snap["radius"], rtol=1e-9)
        np.testing.assert_allclose(g["point_data"]["velocity"], snap["vel"], rtol=1e-9)
        np.testing.assert_array_equal(g["verts"]["connectivity"], np.arange(n))
        np.testing.assert_array_equal(g["verts"]["offsets"], np.arange(1, n + 1))

        m = _read_vtp(out / f"run_net_{k:05d}.vtp")
        assert m["n_points"] == len(snap["nodes"]) and m["n_verts"] == 0
        assert m["n_lines"] == len(snap["bonds"]) == len(m["cell_data"]["bond_force_N"])
        np.testing.assert_array_equal(m["lines"]["connectivity"].reshape(-1, 2), snap["bonds"])
        np.testing.assert_array_equal(m["lines"]["offsets"], 2 * np.arange(1, len(snap["bonds"]) + 1))
        np.testing.assert_allclose(m["cell_data"]["bond_force_N"], snap["force"], rtol=1e-9)
        np.testing.assert_allclose(m["point_data"]["displacement_m"], snap["nodes"] - nodes0, atol=1e-12)

    for name, parts in (("run.pvd", {"0", "1"}), ("run_grains.pvd", {"0"}), ("run_net.pvd", {"0"})):
        root = ET.parse(out / name).getroot()
        assert root.get("type") == "Collection"
        sets = root.findall("Collection/DataSet")
        assert {d.get("part") for d in sets} == parts
        assert all((out / d.get("file")).is_file() for d in sets)
        times = sorted({float(d.get("timestep")) for d in sets})
        np.testing.assert_allclose(times, [s["time_s"] for s in truth])


def test_vtk_export_without_barrier_and_without_debris(tmp_path):
    h5 = tmp_path / "open.h5"
    make_run(h5, barrier=False)
    paths = export_vtk(str(h5), str(tmp_path / "a"))
    assert not any("_net" in os.path.basename(p) for p in paths)
    assert sum(p.endswith(".vtp") for p in paths) == 2

    h5 = tmp_path / "static.h5"
    make_run(h5, debris=False)
    paths = export_vtk(str(h5), str(tmp_path / "b"))
    assert sum(p.endswith(".vtp") for p in paths) == 2 and not any("_grains_" in p for p in paths)
    root = ET.parse(tmp_path / "b" / "static_net.pvd").getroot()
    assert [float(d.get("timestep")) for d in root.findall("Collection/DataSet")] == pytest.approx([0.05, 0.1])

    h5 = tmp_path / "none.h5"
    make_run(h5, snapshots=0)
    assert export_vtk(str(h5), str(tmp_path / "c")) == []



def test_held_by_net_counts_the_bulge_and_not_what_went_past_or_over():
    """``studies.runs.held_by_net`` on a net installed at x = 6 m over a 1 m square (y up, z
    across, nodes 0.05 m apart) that bulges downstream to x = 6.8 m at its centre: a grain in
    the bulge is held, one past the bulge or above the net's top is not, one upstream of the
    line is not a grain past it."""
    from studies.runs import held_by_net
    y, z = np.meshgrid(np.linspace(0, 1, 21), np.linspace(0, 1, 21), indexing="ij")
    installed = np.column_stack([np.full(y.size, 6.0), y.ravel(), z.ravel()])
    bulge = 0.8 * (1 - ((y.ravel() - 0.5) / 0.5) ** 2) * (1 - ((z.ravel() - 0.5) / 0.5) ** 2)
    deformed = installed + np.column_stack([bulge, 0 * bulge, 0 * bulge])
    grains = np.array([(6.4, 0.5, 0.5), (6.79, 0.5, 0.5), (6.85, 0.5, 0.5), (7.2, 0.5, 0.5),
                       (6.3, 1.3, 0.5), (5.5, 0.5, 0.5), (6.2, 0.02, 0.02)])
    radii = np.full(len(grains), 0.02)
    held = held_by_net(grains, radii, deformed, installed, line_x_m=6.0)
    # in the bulge; its upstream side (x - r = 6.77) behind the net's 6.8; its upstream side
    # (6.83) past the net; far past; 0.3 m above the top; upstream of the line; past the
    # net near its anchored corner, which moves 0.1 m at most within reach
    np.testing.assert_array_equal(held, [True, True, False, False, False, False, False])


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
