"""Case writer: an OpenFOAM case for debrisInterFoam (and, field for field, for interFoam); its
dictionaries are ``fluid.dictionaries``, the water's starting fractions ``fluid.fractions``.

The mesh is one blockMesh box, so the cell order is known: cell id = i + nx*(j + ny*k) with i
along x fastest. The coupling side should not rely on it blindly: FluidClient checks the
solver's handshake centres against FluidCase.cell_centres() (fluid/client.py).

Boundary kinds (SPEC "Frame"):
    wall        no-slip wall: U noSlip, p_rgh fixedFluxPressure, alpha zeroGradient
    slip        frictionless wall (used by verification cases)
    atmosphere  F4: p_rgh totalPressure p0 = 0, U pressureInletOutletVelocity,
                alpha inletOutlet (air comes in)
    outlet      F3: zero gradient out, nothing comes back in (U inletOutlet 0, alpha inletOutlet
                0, p_rgh zeroGradient)
    pressure    fixed static pressure p (Pa, key "p_Pa"), water or air coming in as needed
                ("inlet_alpha", default 1): p_rgh prghPressure
    empty       the third direction of a 2-D case
"""
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from base.fluid import FluidSpec
from base.grid import BoxCells
from base.validate import ParameterError, check_choice, check_int, positive

from .dictionaries import (internal_field, write_block_mesh, write_constant, write_system,
                           write_vol_field)
from .foam import run_foam
from .fractions import box_fraction, cell_centres, plane_fraction

FACES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")
KINDS = {"wall", "slip", "atmosphere", "outlet", "pressure", "empty"}

@dataclass(frozen=True)
class Patch:
    """One face of the box: OpenFOAM patch name, boundary kind and its values."""
    name: str
    kind: str
    p_Pa: float = 0.0
    inlet_alpha: float = 1.0

    def __post_init__(self):
        check_choice(f"patch {self.name}.kind", self.kind, KINDS)


@dataclass(frozen=True)
class FluidCase(BoxCells):
    """A written case: where it is and what its mesh is."""
    path: Path
    size_m: tuple
    n_cells_xyz: tuple
    gravity_m_s2: tuple
    fluid: FluidSpec
    patches: dict = field(default_factory=dict)

    @property
    def closed(self):
        """No boundary fixes the pressure level (needs pRefCell)."""
        return not any(p.kind in ("atmosphere", "pressure", "outlet")
                       for p in self.patches.values())

    def cell_centres(self):
        """Centres in the solver's cell order, shape (n, 3)."""
        return cell_centres(self.size_m, self.n_cells_xyz)

    def cell_volumes(self):
        dx, dy, dz = self.cell_size_m
        return np.full(self.n_cells, dx * dy * dz)

    def cell_of(self, points):
        """Cell id of each point (shape (m, 3)); -1 outside the box."""
        pts = np.atleast_2d(np.asarray(points, float))
        n = np.array(self.n_cells_xyz)
        ijk = np.floor(pts / np.array(self.cell_size_m)).astype(np.int64)
        inside = np.all((pts >= 0) & (pts <= np.array(self.size_m)), axis=1)
        ijk = np.minimum(np.maximum(ijk, 0), n - 1)
        ids = ijk[:, 0] + n[0] * (ijk[:, 1] + n[1] * ijk[:, 2])
        return np.where(inside, ids, -1)


def write_box_case(case_dir, size_m, n_cells_xyz, gravity_m_s2, fluid=None, patches=None, *,
                   water_boxes=(), water_below_plane=None, alpha=None, epsf=None, Ksl=None,
                   Us=None, U=None, end_time_s=None, write_interval_s=None,
                   adjust_time_step=True, delta_t_s=None, n_procs=2, decompose_n=None,
                   run_blockmesh=True):
    """Write a box case [0, Lx] x [0, Ly] x [0, Lz] with n_cells_xyz cells.

    patches: {face: Patch} for the six faces xmin ... zmax (walls where not given).
    Water (alpha = 1): the union of water_boxes (each ((x0,x1),(y0,y1),(z0,z1)), exact cell
    fractions, not overlapping), the half-space below water_below_plane = (point, normal), or an
    explicit per-cell alpha. epsf, Ksl [kg/m3/s], Us [m/s], U: per-cell arrays (or scalars) in
    cell order, written to 0/ when given (the solver defaults are epsf 1, Ksl 0, Us 0, U 0).
    decomposeParDict: simple, split decompose_n (default (n_procs, 1, 1)) along x, y, z."""
    fluid = fluid or FluidSpec()
    case = Path(case_dir)
    size = tuple(float(positive(f"case.size_m[{i}]", s)) for i, s in enumerate(size_m))
    n = tuple(check_int(f"case.n_cells_xyz[{i}]", k, 1, 10**6) for i, k in enumerate(n_cells_xyz))
    g = tuple(float(x) for x in gravity_m_s2)
    pt = {f: Patch(f, "wall") for f in FACES}
    for f, p in (patches or {}).items():
        check_choice("case.patches face", f, set(FACES))
        pt[f] = p
    ncell = n[0] * n[1] * n[2]

    if alpha is None:
        a = np.zeros(ncell)
        for box in water_boxes:
            a += box_fraction(size, n, box)
        if water_below_plane is not None:
            a += plane_fraction(size, n, *water_below_plane)
        a = np.clip(a, 0.0, 1.0)
    else:
        a = np.broadcast_to(np.asarray(alpha, float), (ncell,)).copy()

    case.mkdir(parents=True, exist_ok=True)
    for sub in ("0", "constant", "system"):
        (case / sub).mkdir(exist_ok=True)
    write_block_mesh(case, size, n, pt)
    fc = FluidCase(case, size, n, g, fluid, pt)
    dn = tuple(decompose_n or (check_int("case.n_procs", n_procs, 1, 1024), 1, 1))
    write_system(case, fluid, end_time_s or fluid.end_time_s, write_interval_s or fluid.write_interval_s,
            adjust_time_step, delta_t_s or fluid.initial_delta_t_s, dn)
    write_constant(case, fluid, g)

    an = f"alpha.{fluid.water.name}"
    u0 = np.zeros((ncell, 3)) if U is None else np.broadcast_to(np.asarray(U, float), (ncell, 3))
    write_vol_field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", internal_field(u0, "vector"), pt, an)
    write_vol_field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0", pt, an)
    write_vol_field(case, an, "volScalarField", "[0 0 0 0 0 0 0]", internal_field(a, "scalar"), pt, an)
    if epsf is not None:
        e = np.broadcast_to(np.asarray(epsf, float), (ncell,))
        if np.any(e <= 0) or np.any(e > 1):
            raise ParameterError("case.epsf: allowed range is (0, 1]")
        write_vol_field(case, "epsf", "volScalarField", "[0 0 0 0 0 0 0]", internal_field(e, "scalar"), pt, an)
    if Ksl is not None:
        k = np.broadcast_to(np.asarray(Ksl, float), (ncell,))
        if np.any(k < 0):
            raise ParameterError("case.Ksl: must be >= 0")
        write_vol_field(case, "Ksl", "volScalarField", "[1 -3 -1 0 0 0 0]", internal_field(k, "scalar"), pt, an)
    if Us is not None:
        us = np.broadcast_to(np.asarray(Us, float), (ncell, 3))
        write_vol_field(case, "Us", "volVectorField", "[0 1 -1 0 0 0 0]", internal_field(us, "vector"), pt, an)
    (case / "case.foam").touch()
    if run_blockmesh:
        run_foam(["blockMesh"], case, timeout_s=120)
    return fc


def channel_cells(channel, cell_size_m):
    """Cell counts along x, y, z for the channel at the requested cell size (nearest whole)."""
    positive("fluid.cell_size_m", cell_size_m)
    return tuple(max(1, int(round(L / cell_size_m)))
                 for L in (channel.length_m, channel.height_m, channel.width_m))


def block_water_box(channel):
    """The debris block, where a channel case's water starts: ((x0, x1), (y0, y1), (z0, z1))."""
    return ((0.0, channel.block_length_m), (0.0, channel.block_height_m), (0.0, channel.width_m))


def write_channel_case(case_dir, channel, fluid=None, *, water_in_block=True, closed_end=False,
                       epsf=None, Ksl=None, Us=None, end_time_s=None, n_procs=2, run_blockmesh=True):
    """The channel of SPEC "Frame": box L3 x H x W, x down the slope, y normal to the bed.

    F1 bed (y = 0), F2 upstream end (x = 0), F5/F6 side walls (z = 0, W): no-slip walls;
    F3 (x = L3) an open end at p = 0 (a free outfall: water and grains leave the channel
    there; air may come back in), or a wall too with ``closed_end`` (a tank); F4 (y = H)
    atmosphere. Gravity channel.gravity_m_s2().
    F3 is not the SPEC's zero-gradient outlet: zero-gradient pressure and velocity together
    leave the outlet flux undetermined, and the air at F3 ran away in coupled impacts.
    Water initially fills the debris block [0, L1] x [0, H1] x [0, W] (exact cell fractions)."""
    fluid = fluid or FluidSpec()
    n = channel_cells(channel, fluid.cell_size_m)
    patches = {
        "xmin": Patch("upstream", "wall"),
        "xmax": Patch("end", "wall") if closed_end else Patch("outlet", "pressure", p_Pa=0.0, inlet_alpha=0.0),
        "ymin": Patch("bed", "wall"),
        "ymax": Patch("atmosphere", "atmosphere"),
        "zmin": Patch("side_z0", "wall"),
        "zmax": Patch("side_zW", "wall"),
    }
    boxes = (block_water_box(channel),) if water_in_block else ()
    return write_box_case(case_dir, (channel.length_m, channel.height_m, channel.width_m), n,
                          channel.gravity_m_s2(), fluid, patches, water_boxes=boxes, epsf=epsf,
                          Ksl=Ksl, Us=Us, end_time_s=end_time_s, n_procs=n_procs,
                          run_blockmesh=run_blockmesh)


def restart_case(case_dir, time_s, rel_tol=1e-8):
    """Make a written case start from its time directory ``time_s`` (a resumed coupled run):
    time directories after it are removed (written after the DEM checkpoint the run resumes
    from), ``startFrom latestTime`` is set; returns that directory's time. Raises
    FileNotFoundError when no directory holds ``time_s``."""
    case = Path(case_dir)
    times = {}
    for d in case.iterdir():
        try:
            t = float(d.name)
        except ValueError:
            continue
        if d.is_dir() and t > 0:
            times[t] = d
    match = [t for t in times if abs(t - time_s) <= rel_tol * max(abs(time_s), 1e-300)]
    if not match:
        raise FileNotFoundError(f"{case}: no fluid time directory at t = {time_s:.10g} s "
                                f"(present: {sorted(times)}); the fluid was not saved with the checkpoint")
    for t, d in times.items():
        if t > match[0]:
            shutil.rmtree(d)
    cd = case / "system" / "controlDict"
    text = re.sub(r"^startFrom\s+\w+;", "startFrom       latestTime;", cd.read_text(), flags=re.M)
    # the solver lengthens its time names as the steps shrink against the time; started again
    # at its controlDict's precision it would look for a shorter name than the one it wrote
    name = times[match[0]].name
    digits = next((k for k in range(1, 18) if f"{match[0]:.{k}g}" == name), None)
    if digits is not None:
        text = re.sub(r"^timePrecision\s+(\d+);",
                      lambda m: f"timePrecision   {max(digits, int(m.group(1)))};", text, flags=re.M)
    cd.write_text(text)
    return match[0]
