"""Case writer: an OpenFOAM case for debrisInterFoam (and, field for field, for interFoam).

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

from .foam import run_foam

FACES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")
KINDS = {"wall", "slip", "atmosphere", "outlet", "pressure", "empty"}

HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  Written by fluid/case.py (debrisflow) for OpenFOAM v1912
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
"""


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
        return _centres(self.size_m, self.n_cells_xyz)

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


def _centres(size, n):
    d = [L / k for L, k in zip(size, n)]
    xs = (np.arange(n[0]) + 0.5) * d[0]
    ys = (np.arange(n[1]) + 0.5) * d[1]
    zs = (np.arange(n[2]) + 0.5) * d[2]
    Z, Y, X = np.meshgrid(zs, ys, xs, indexing="ij")     # x fastest
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])


# ----------------------------------------------------------------------------------- geometry
def box_fraction(size, n, box):
    """Exact volume fraction of each cell inside the axis-aligned box ((x0,x1),(y0,y1),(z0,z1))."""
    fr = []
    for axis in range(3):
        d = size[axis] / n[axis]
        lo = np.arange(n[axis]) * d
        a, b = box[axis]
        fr.append(np.clip((np.minimum(lo + d, b) - np.maximum(lo, a)) / d, 0.0, 1.0))
    F = fr[2][:, None, None] * fr[1][None, :, None] * fr[0][None, None, :]
    return F.ravel()


def _clip_area(poly, nrm, c):
    """Area of polygon poly (list of (x, y)) where nrm . p <= c (Sutherland-Hodgman, one edge)."""
    out = []
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        fp, fq = nrm[0] * p[0] + nrm[1] * p[1] - c, nrm[0] * q[0] + nrm[1] * q[1] - c
        if fp <= 0:
            out.append(p)
        if fp * fq < 0:
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    if len(out) < 3:
        return 0.0
    x = np.array([o[0] for o in out])
    y = np.array([o[1] for o in out])
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def plane_fraction(size, n, point, normal):
    """Exact volume fraction of each cell on the side (r - point) . normal <= 0.

    The normal must lie in the x-y plane (the channel's tilt plane); cells are prisms in z."""
    nx_, ny_, nz_ = normal
    if abs(nz_) > 1e-12:
        raise ParameterError(f"water plane normal={normal!r}: must have a zero z component")
    c = nx_ * point[0] + ny_ * point[1]
    dx, dy = size[0] / n[0], size[1] / n[1]
    fr2 = np.empty((n[1], n[0]))
    for j in range(n[1]):
        for i in range(n[0]):
            x0, y0 = i * dx, j * dy
            poly = [(x0, y0), (x0 + dx, y0), (x0 + dx, y0 + dy), (x0, y0 + dy)]
            fr2[j, i] = _clip_area(poly, (nx_, ny_), c) / (dx * dy)
    return np.tile(fr2.ravel(), n[2])


# ------------------------------------------------------------------------------- file writing
def _fmt(v):
    return f"{float(v):.12g}"


def _vec(v):
    return "(" + " ".join(_fmt(c) for c in v) + ")"


def _write(path, cls, loc, obj, body):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER.format(cls=cls, loc=loc, obj=obj) + body + "\n")


def _internal(values, kind):
    """internalField entry: uniform when all equal, else a nonuniform list."""
    a = np.asarray(values, float)
    if kind == "scalar":
        if np.all(a == a.flat[0]):
            return f"uniform {_fmt(a.flat[0])}"
        body = "\n".join(f"{v:.12g}" for v in a)
        return f"nonuniform List<scalar>\n{a.size}\n(\n{body}\n)"
    a = a.reshape(-1, 3)
    if np.all(a == a[0]):
        return f"uniform {_vec(a[0])}"
    body = "\n".join(_vec(r) for r in a)
    return f"nonuniform List<vector>\n{len(a)}\n(\n{body}\n)"


def _bc(field_name, patch, alpha_name):
    k = patch.kind
    if k == "empty":
        return "type empty;"
    if field_name == "U":
        return {
            "wall": "type noSlip;",
            "slip": "type slip;",
            "atmosphere": "type pressureInletOutletVelocity; value uniform (0 0 0);",
            "outlet": "type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0);",
            "pressure": "type pressureInletOutletVelocity; value uniform (0 0 0);",
        }[k]
    if field_name == "p_rgh":
        return {
            "wall": "type fixedFluxPressure; value uniform 0;",
            "slip": "type fixedFluxPressure; value uniform 0;",
            "atmosphere": "type totalPressure; p0 uniform 0; value uniform 0;",
            "outlet": "type zeroGradient;",
            "pressure": f"type prghPressure; p uniform {_fmt(patch.p_Pa)}; value uniform 0;",
        }[k]
    if field_name == alpha_name:
        return {
            "wall": "type zeroGradient;",
            "slip": "type zeroGradient;",
            "atmosphere": "type inletOutlet; inletValue uniform 0; value uniform 0;",
            "outlet": "type inletOutlet; inletValue uniform 0; value uniform 0;",
            "pressure": (f"type inletOutlet; inletValue uniform {_fmt(patch.inlet_alpha)}; "
                         f"value uniform {_fmt(patch.inlet_alpha)};"),
        }[k]
    # epsf, Ksl, Us: the particles' fields, zero gradient everywhere
    return "type zeroGradient;"


def _vol_field(case, name, cls, dims, internal, patches, alpha_name):
    bcs = "\n".join(f"    {p.name}\n    {{\n        {_bc(name, p, alpha_name)}\n    }}"
                    for p in patches.values())
    body = (f"dimensions      {dims};\n\ninternalField   {internal};\n\n"
            f"boundaryField\n{{\n{bcs}\n}}\n")
    _write(case / "0" / name, cls, "0", name, body)


def _block_mesh(case, size, n, patches):
    L = size
    v = [(0, 0, 0), (L[0], 0, 0), (L[0], L[1], 0), (0, L[1], 0),
         (0, 0, L[2]), (L[0], 0, L[2]), (L[0], L[1], L[2]), (0, L[1], L[2])]
    faces = {"xmin": "(0 4 7 3)", "xmax": "(1 2 6 5)", "ymin": "(0 1 5 4)",
             "ymax": "(3 7 6 2)", "zmin": "(0 3 2 1)", "zmax": "(4 5 6 7)"}
    bnd = []
    for face, p in patches.items():
        t = {"wall": "wall", "slip": "wall", "empty": "empty"}.get(p.kind, "patch")
        bnd.append(f"    {p.name}\n    {{\n        type {t};\n        faces ({faces[face]});\n    }}")
    body = ("convertToMeters 1;\n\nvertices\n(\n" + "\n".join("    " + _vec(x) for x in v)
            + "\n);\n\nblocks\n(\n    hex (0 1 2 3 4 5 6 7) ("
            + " ".join(str(k) for k in n) + ") simpleGrading (1 1 1)\n);\n\nedges ();\n\n"
            + "boundary\n(\n" + "\n".join(bnd) + "\n);\n\nmergePatchPairs ();\n")
    _write(case / "system" / "blockMeshDict", "dictionary", "system", "blockMeshDict", body)


def _system(case, fluid, end_time_s, write_interval_s, adjust_time_step, delta_t_s,
            decompose_n):
    cd = f"""application     debrisInterFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {_fmt(end_time_s)};
deltaT          {_fmt(delta_t_s)};
writeControl    adjustableRunTime;
writeInterval   {_fmt(write_interval_s)};
purgeWrite      0;
writeFormat     ascii;
writePrecision  12;
writeCompression off;
timeFormat      general;
timePrecision   10;
runTimeModifiable no;
adjustTimeStep  {'yes' if adjust_time_step else 'no'};
maxCo           {_fmt(fluid.max_co)};
maxAlphaCo      {_fmt(fluid.max_alpha_co)};
maxDeltaT       {_fmt(fluid.max_delta_t_s)};
"""
    _write(case / "system" / "controlDict", "dictionary", "system", "controlDict", cd)
    fs = """ddtSchemes      { default Euler; }
gradSchemes     { default Gauss linear; }
divSchemes
{
    default                             none;
    div(rhoPhi,U)                       Gauss linearUpwind grad(U);
    div(phi,alpha)                      Gauss vanLeer;
    div(phirb,alpha)                    Gauss linear;
    div((muEps*dev2(T(grad(U)))))       Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes   { default corrected; }
"""
    _write(case / "system" / "fvSchemes", "dictionary", "system", "fvSchemes", fs)
    an = f"alpha.{fluid.water.name}"
    if fluid.p_solver == "GAMG":
        psolver = "solver GAMG; smoother DIC;"
    else:
        psolver = "solver PCG; preconditioner DIC;"
    fv = f"""solvers
{{
    "{an}.*"
    {{
        nAlphaCorr      {fluid.n_alpha_corr};
        nAlphaSubCycles {fluid.n_alpha_subcycles};
        cAlpha          {_fmt(fluid.c_alpha)};
        MULESCorr       no;
        nLimiterIter    3;
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }}
    p_rgh
    {{
        {psolver}
        tolerance       {_fmt(fluid.p_tolerance)};
        relTol          0.05;
    }}
    p_rghFinal
    {{
        $p_rgh;
        relTol          0;
    }}
    "pcorr.*"       // interFoam's correctPhi (debrisInterFoam does not use it)
    {{
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-8;
        relTol          0;
    }}
    "U.*"
    {{
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }}
}}

PIMPLE
{{
    momentumPredictor   no;
    nOuterCorrectors    {fluid.n_outer_correctors};
    nCorrectors         {fluid.n_correctors};
    nNonOrthogonalCorrectors 0;
    pRefCell            0;
    pRefValue           0;
}}
"""
    _write(case / "system" / "fvSolution", "dictionary", "system", "fvSolution", fv)
    n_procs = decompose_n[0] * decompose_n[1] * decompose_n[2]
    dp = f"""numberOfSubdomains {n_procs};
method          simple;
coeffs
{{
    n           ({decompose_n[0]} {decompose_n[1]} {decompose_n[2]});
}}
"""
    _write(case / "system" / "decomposeParDict", "dictionary", "system", "decomposeParDict", dp)


def _constant(case, fluid, gravity):
    w, a = fluid.water, fluid.air
    tp = f"""phases          ({w.name} {a.name});

{w.name}
{{
    transportModel  Newtonian;
    nu              {_fmt(w.mu_Pa_s / w.rho_kg_m3)};
    rho             {_fmt(w.rho_kg_m3)};
}}

{a.name}
{{
    transportModel  Newtonian;
    nu              {_fmt(a.mu_Pa_s / a.rho_kg_m3)};
    rho             {_fmt(a.rho_kg_m3)};
}}

sigma           {_fmt(fluid.surface_tension_N_m)};
"""
    _write(case / "constant" / "transportProperties", "dictionary", "constant",
           "transportProperties", tp)
    # read by interFoam only: debrisInterFoam is laminar by construction
    _write(case / "constant" / "turbulenceProperties", "dictionary", "constant",
           "turbulenceProperties", "simulationType  laminar;\n")
    _write(case / "constant" / "g", "uniformDimensionedVectorField", "constant", "g",
           f"dimensions      [0 1 -2 0 0 0 0];\nvalue           {_vec(gravity)};\n")
    dp = (f"epsfMin         {_fmt(fluid.eps_f_min)};\n"
          f"maxVelocity     {_fmt(fluid.max_velocity_m_s)};\n"
          f"pressureForm    {fluid.pressure_form};\n")
    _write(case / "constant" / "debrisProperties", "dictionary", "constant",
           "debrisProperties", dp)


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
    _block_mesh(case, size, n, pt)
    fc = FluidCase(case, size, n, g, fluid, pt)
    dn = tuple(decompose_n or (check_int("case.n_procs", n_procs, 1, 1024), 1, 1))
    _system(case, fluid, end_time_s or fluid.end_time_s, write_interval_s or fluid.write_interval_s,
            adjust_time_step, delta_t_s or fluid.initial_delta_t_s, dn)
    _constant(case, fluid, g)

    an = f"alpha.{fluid.water.name}"
    u0 = np.zeros((ncell, 3)) if U is None else np.broadcast_to(np.asarray(U, float), (ncell, 3))
    _vol_field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", _internal(u0, "vector"), pt, an)
    _vol_field(case, "p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "uniform 0", pt, an)
    _vol_field(case, an, "volScalarField", "[0 0 0 0 0 0 0]", _internal(a, "scalar"), pt, an)
    if epsf is not None:
        e = np.broadcast_to(np.asarray(epsf, float), (ncell,))
        if np.any(e <= 0) or np.any(e > 1):
            raise ParameterError("case.epsf: allowed range is (0, 1]")
        _vol_field(case, "epsf", "volScalarField", "[0 0 0 0 0 0 0]", _internal(e, "scalar"), pt, an)
    if Ksl is not None:
        k = np.broadcast_to(np.asarray(Ksl, float), (ncell,))
        if np.any(k < 0):
            raise ParameterError("case.Ksl: must be >= 0")
        _vol_field(case, "Ksl", "volScalarField", "[1 -3 -1 0 0 0 0]", _internal(k, "scalar"), pt, an)
    if Us is not None:
        us = np.broadcast_to(np.asarray(Us, float), (ncell, 3))
        _vol_field(case, "Us", "volVectorField", "[0 1 -1 0 0 0 0]", _internal(us, "vector"), pt, an)
    (case / "case.foam").touch()
    if run_blockmesh:
        run_foam(["blockMesh"], case, timeout_s=120)
    return fc


def channel_cells(channel, cell_size_m):
    """Cell counts along x, y, z for the channel at the requested cell size (nearest whole)."""
    positive("fluid.cell_size_m", cell_size_m)
    return tuple(max(1, int(round(L / cell_size_m)))
                 for L in (channel.length_m, channel.height_m, channel.width_m))


def write_channel_case(case_dir, channel, fluid=None, *, water_in_block=True, epsf=None,
                       Ksl=None, Us=None, end_time_s=None, n_procs=2, run_blockmesh=True):
    """The channel of SPEC "Frame": box L3 x H x W, x down the slope, y normal to the bed.

    F1 bed (y = 0), F2 upstream end (x = 0), F5/F6 side walls (z = 0, W): no-slip walls;
    F3 (x = L3) an open end at p = 0 (a free outfall: water and grains leave the channel
    there; air may come back in), F4 (y = H) atmosphere. Gravity channel.gravity_m_s2().
    F3 is not the SPEC's zero-gradient outlet: zero-gradient pressure and velocity together
    leave the outlet flux undetermined, and the air at F3 ran away in coupled impacts.
    Water initially fills the debris block [0, L1] x [0, H1] x [0, W] (exact cell fractions)."""
    fluid = fluid or FluidSpec()
    n = channel_cells(channel, fluid.cell_size_m)
    patches = {
        "xmin": Patch("upstream", "wall"),
        "xmax": Patch("outlet", "pressure", p_Pa=0.0, inlet_alpha=0.0),
        "ymin": Patch("bed", "wall"),
        "ymax": Patch("atmosphere", "atmosphere"),
        "zmin": Patch("side_z0", "wall"),
        "zmax": Patch("side_zW", "wall"),
    }
    boxes = ()
    if water_in_block:
        boxes = (((0.0, channel.block_length_m), (0.0, channel.block_height_m),
                  (0.0, channel.width_m)),)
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
    cd.write_text(re.sub(r"^startFrom\s+\w+;", "startFrom       latestTime;", cd.read_text(), flags=re.M))
    return match[0]
