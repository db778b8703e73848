"""Export one run's snapshots to ParaView: XML PolyData (.vtp, ASCII) files and .pvd collections.

    /usr/bin/python3 -m studies.export_vtk RUN.h5 OUT_DIR

Reads only the HDF5 file (``snapshots/<index>/``). For each snapshot it writes

* ``<stem>_grains_<index>.vtp``: one point (and one vertex cell) per grain, point data
  ``radius`` [m], ``velocity`` [m/s] (3 components) and ``speed`` [m/s];
* ``<stem>_net_<index>.vtp`` (only if the snapshot holds a net): one point per node, one
  line cell per intact bond, cell data ``bond_force_N`` [N], point data ``displacement_m``
  [m] (from ``final/node_initial_positions_m`` when the file has it);

and the collections ``<stem>.pvd`` (both parts, ParaView shows a multiblock),
``<stem>_grains.pvd`` and ``<stem>_net.pvd``, with each snapshot's time, so ParaView
animates them. Render grains with a Glyph filter (sphere, scale by ``radius``, factor 2).
"""
import os
import sys
from xml.sax.saxutils import quoteattr

import h5py
import numpy as np


def _ascii(values, fmt):
    flat = np.asarray(values).reshape(-1)
    if flat.size == 0:
        return ""
    return " ".join(fmt % v for v in flat)


def _data_array(name, values, vtk_type, components=1):
    fmt = "%d" if vtk_type.startswith("Int") else "%.10g"
    name_attr = f" Name={quoteattr(name)}" if name else ""
    comp_attr = f' NumberOfComponents="{components}"' if components != 1 else ""
    return (f'        <DataArray type="{vtk_type}"{name_attr}{comp_attr} format="ascii">\n'
            f"          {_ascii(values, fmt)}\n        </DataArray>\n")


def write_vtp(path, points, point_data=(), cell_data=(), verts=None, lines=None, active=()):
    """Write an ASCII XML PolyData file. ``points`` (N,3); ``verts`` (V,) point indices, one
    vertex cell each; ``lines`` (L,2) point indices, one two-point line cell each; data are
    ``(name, array)`` pairs, arrays (N,) or (N,k) for points, (V+L,) or (V+L,k) for cells
    (vertex cells come first, as VTK orders them). ``active`` names the arrays ParaView
    selects by default (as Scalars if 1-component, Vectors if 3)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    verts = np.zeros(0, dtype=np.int64) if verts is None else np.asarray(verts, dtype=np.int64).reshape(-1)
    lines = np.zeros((0, 2), dtype=np.int64) if lines is None else np.asarray(lines, dtype=np.int64).reshape(-1, 2)
    n_cells = len(verts) + len(lines)
    out = ['<?xml version="1.0"?>\n',
           '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">\n',
           "  <PolyData>\n",
           f'    <Piece NumberOfPoints="{len(points)}" NumberOfVerts="{len(verts)}" '
           f'NumberOfLines="{len(lines)}" NumberOfStrips="0" NumberOfPolys="0">\n']

    def data_block(tag, items, count):
        if not items:
            return
        chosen = ""
        for name, values in items:
            a = np.asarray(values)
            kind = "Scalars" if a.ndim == 1 else "Vectors" if a.shape[1] == 3 else None
            if name in active and kind and kind not in chosen:
                chosen += f" {kind}={quoteattr(name)}"
        out.append(f"      <{tag}{chosen}>\n")
        for name, values in items:
            a = np.asarray(values, dtype=float)
            if a.shape[0] != count:
                raise ValueError(f"{tag} {name!r}: {a.shape[0]} values for {count} entities")
            out.append(_data_array(name, a, "Float64", 1 if a.ndim == 1 else a.shape[1]))
        out.append(f"      </{tag}>\n")

    data_block("PointData", list(point_data), len(points))
    data_block("CellData", list(cell_data), n_cells)
    out.append("      <Points>\n")
    out.append(_data_array(None, points, "Float64", 3))
    out.append("      </Points>\n")
    for tag, conn, per in (("Verts", verts, 1), ("Lines", lines, 2)):
        out.append(f"      <{tag}>\n")
        out.append(_data_array("connectivity", conn, "Int64"))
        out.append(_data_array("offsets", per * np.arange(1, len(conn) + 1), "Int64"))
        out.append(f"      </{tag}>\n")
    out.append("    </Piece>\n  </PolyData>\n</VTKFile>\n")
    with open(path, "w") as fh:
        fh.write("".join(out))
    return path


def write_pvd(path, entries):
    """``entries``: (time, part, file path); written relative to the .pvd's folder."""
    base = os.path.dirname(os.path.abspath(path))
    out = ['<?xml version="1.0"?>\n',
           '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n', "  <Collection>\n"]
    for time, part, file in entries:
        rel = os.path.relpath(os.path.abspath(file), base)
        out.append(f'    <DataSet timestep="{time:.10g}" group="" part="{part}" file={quoteattr(rel)}/>\n')
    out.append("  </Collection>\n</VTKFile>\n")
    with open(path, "w") as fh:
        fh.write("".join(out))
    return path


def _snapshot_time(group, index):
    for ds in group.values():
        if isinstance(ds, h5py.Dataset) and "time_s" in ds.attrs:
            return float(ds.attrs["time_s"])
    if "time_s" in group.attrs:
        return float(group.attrs["time_s"])
    return float(index)


def export_vtk(h5_path, out_dir):
    """Write the snapshots' .vtp files and the .pvd collections; return the written paths
    (collections last). A run without snapshots writes nothing and returns []."""
    os.makedirs(out_dir, exist_ok=True)
    stem = os.path.splitext(os.path.basename(h5_path))[0]
    grains, net, written = [], [], []
    with h5py.File(h5_path, "r") as f:
        if "snapshots" not in f:
            return []
        initial = f["final/node_initial_positions_m"][()] if "final/node_initial_positions_m" in f else None
        for key in sorted(f["snapshots"], key=int):
            g = f["snapshots"][key]
            t = _snapshot_time(g, int(key))
            if "grain_positions_m" in g:
                pos = np.asarray(g["grain_positions_m"][()], dtype=float).reshape(-1, 3)
                n = len(pos)
                rad = (np.asarray(g["grain_radii_m"][()], dtype=float).reshape(-1) if "grain_radii_m" in g
                       else np.full(n, np.nan))
                vel = (np.asarray(g["grain_velocities_m_s"][()], dtype=float).reshape(-1, 3)
                       if "grain_velocities_m_s" in g else np.zeros((n, 3)))
                path = os.path.join(out_dir, f"{stem}_grains_{key}.vtp")
                write_vtp(path, pos, point_data=[("radius", rad), ("velocity", vel),
                                                 ("speed", np.linalg.norm(vel, axis=1))],
                          verts=np.arange(n), active=("radius", "velocity"))
                grains.append((t, 0, path))
                written.append(path)
            if "node_positions_m" in g:
                nodes = np.asarray(g["node_positions_m"][()], dtype=float).reshape(-1, 3)
                bonds = (np.asarray(g["bond_nodes"][()], dtype=np.int64).reshape(-1, 2) if "bond_nodes" in g
                         else np.zeros((0, 2), dtype=np.int64))
                force = (np.asarray(g["bond_force_N"][()], dtype=float).reshape(-1) if "bond_force_N" in g
                         else np.full(len(bonds), np.nan))
                point_data = []
                if initial is not None and len(initial) == len(nodes):
                    point_data.append(("displacement_m", nodes - initial))
                path = os.path.join(out_dir, f"{stem}_net_{key}.vtp")
                write_vtp(path, nodes, point_data=point_data, cell_data=[("bond_force_N", force)],
                          lines=bonds, active=("bond_force_N", "displacement_m"))
                net.append((t, 1, path))
                written.append(path)
    if grains or net:
        written.append(write_pvd(os.path.join(out_dir, f"{stem}.pvd"), grains + net))
    if grains:
        written.append(write_pvd(os.path.join(out_dir, f"{stem}_grains.pvd"), [(t, 0, p) for t, _, p in grains]))
    if net:
        written.append(write_pvd(os.path.join(out_dir, f"{stem}_net.pvd"), [(t, 0, p) for t, _, p in net]))
    return written


def main(argv):
    if len(argv) != 2:
        sys.exit(__doc__)
    written = export_vtk(argv[0], argv[1])
    if not written:
        print(f"{argv[0]}: no snapshots, nothing written", file=sys.stderr)
        return
    pvds = [p for p in written if p.endswith(".pvd")]
    print(f"{len(written) - len(pvds)} .vtp files in {argv[1]}")
    for p in pvds:
        print(p)


if __name__ == "__main__":
    main(sys.argv[1:])
