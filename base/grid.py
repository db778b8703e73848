"""A box of equal cells, nx x ny x nz over size_m: what the fluid's case and the coupling's mesh
share (blockMesh's numbering is ``coupling.mapping``'s)."""


class BoxCells:
    """Cell counts and sizes of anything with ``size_m`` (Lx, Ly, Lz) and ``n_cells_xyz``."""

    @property
    def n_cells(self):
        nx, ny, nz = self.n_cells_xyz
        return nx * ny * nz

    @property
    def cell_size_m(self):
        return tuple(L / n for L, n in zip(self.size_m, self.n_cells_xyz))

    @property
    def cell_volume_m3(self):
        dx, dy, dz = self.cell_size_m
        return dx * dy * dz
