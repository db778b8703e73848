"""Points -> cells of the channel's structured blockMesh box, by index arithmetic.

The box [x0, x0+Lx] x [y0, y0+Ly] x [z0, z0+Lz] has nx x ny x nz equal cells; blockMesh numbers
them x fastest, then y, then z: id = i + nx (j + ny k). That order is an assumption about the
solver, so verify_cells() checks it against the centres (and volumes) the solver sends at the
handshake and raises MappingError on any mismatch. Points outside the closed box map to -1.
"""
from dataclasses import dataclass

import numpy as np

from base.grid import BoxCells
from base.validate import ParameterError, check_int, positive


class MappingError(RuntimeError):
    """The solver's cells are not the ones this mapping assumes (order, centres or volumes)."""


@dataclass(frozen=True)
class BoxMesh(BoxCells):
    """A structured box mesh: size_m (Lx, Ly, Lz), n_cells_xyz (nx, ny, nz), origin_m."""
    size_m: tuple
    n_cells_xyz: tuple
    origin_m: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "size_m", tuple(float(positive(f"mesh.size_m[{i}]", s))
                                                 for i, s in enumerate(self.size_m)))
        object.__setattr__(self, "n_cells_xyz", tuple(check_int(f"mesh.n_cells_xyz[{i}]", k, 1)
                                                      for i, k in enumerate(self.n_cells_xyz)))
        object.__setattr__(self, "origin_m", tuple(float(o) for o in self.origin_m))
        if len(self.size_m) != 3 or len(self.n_cells_xyz) != 3 or len(self.origin_m) != 3:
            raise ParameterError("mesh: size_m, n_cells_xyz and origin_m need 3 components")

    @classmethod
    def from_case(cls, case):
        """The mesh of a fluid.FluidCase (its box starts at the origin)."""
        return cls(tuple(case.size_m), tuple(case.n_cells_xyz))

    def flat_index(self, ijk):
        """id = i + nx (j + ny k) for integer triples ijk (..., 3)."""
        ijk = np.asarray(ijk, np.int64)
        nx, ny, _ = self.n_cells_xyz
        return ijk[..., 0] + nx * (ijk[..., 1] + ny * ijk[..., 2])

    def ijk_of(self, points_m):
        """(i, j, k) of each point (..., 3), clamped into the mesh (no inside test)."""
        p = np.asarray(points_m, float)
        ijk = np.floor((p - np.array(self.origin_m)) / np.array(self.cell_size_m)).astype(np.int64)
        return np.clip(ijk, 0, np.array(self.n_cells_xyz) - 1)

    def inside(self, points_m):
        """True where a point lies in the closed box."""
        p = np.asarray(points_m, float) - np.array(self.origin_m)
        return np.all((p >= 0) & (p <= np.array(self.size_m)), axis=-1)

    def cell_index(self, points_m):
        """Cell id of each point (..., 3); -1 outside the box (a point on the far face belongs
        to the last cell)."""
        return np.where(self.inside(points_m), self.flat_index(self.ijk_of(points_m)), -1)

    def centres(self):
        """Cell centres (n_cells, 3) in cell-id order, computed from the ids themselves."""
        ids = np.arange(self.n_cells)
        nx, ny, _ = self.n_cells_xyz
        ijk = np.column_stack([ids % nx, (ids // nx) % ny, ids // (nx * ny)])
        return np.array(self.origin_m) + (ijk + 0.5) * np.array(self.cell_size_m)

    def volumes(self):
        return np.full(self.n_cells, self.cell_volume_m3)

    def verify_cells(self, centres_m, volumes_m3=None, tol_m=None):
        """Raise MappingError unless centres_m (n, 3) (and volumes_m3) are this mesh's cells in
        this order. tol_m defaults to 1e-6 of the smallest cell size."""
        c = np.asarray(centres_m, float)
        if c.shape != (self.n_cells, 3):
            raise MappingError(f"cell mapping: the solver sends {c.shape} centres, the box "
                               f"{self.n_cells_xyz} has {self.n_cells} cells")
        tol = 1e-6 * min(self.cell_size_m) if tol_m is None else float(tol_m)
        dev = np.abs(c - self.centres()).max(axis=1)
        if dev.max() > tol:
            bad = np.flatnonzero(dev > tol)
            i = int(bad[0])
            raise MappingError(
                f"cell mapping: {bad.size} of {self.n_cells} cell centres differ from the "
                f"x-fastest blockMesh order (first: cell {i} at {c[i].tolist()}, index "
                f"arithmetic gives {self.centres()[i].tolist()}; max deviation "
                f"{dev.max():g} m > {tol:g} m)")
        if volumes_m3 is not None:
            v = np.asarray(volumes_m3, float)
            if v.shape != (self.n_cells,):
                raise MappingError(f"cell mapping: {v.shape} volumes for {self.n_cells} cells")
            rel = np.abs(v / self.cell_volume_m3 - 1)
            if rel.max() > 1e-9:
                i = int(rel.argmax())
                raise MappingError(f"cell mapping: cell {i} volume {v[i]:g} m3, the box has "
                                   f"{self.cell_volume_m3:g} m3 (relative {rel.max():g})")
        return True
