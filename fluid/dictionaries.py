"""OpenFOAM's dictionaries for a debrisInterFoam case: the mesh, the fields with their
boundary conditions, system/ (controlDict, fvSchemes, fvSolution, decomposeParDict) and
constant/, from the fluid's description (``base.fluid.FluidSpec``) and the case's patches."""
import numpy as np

HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  Written by fluid/dictionaries.py (debrisflow) for OpenFOAM v1912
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


def fmt(v):
    return f"{float(v):.12g}"


def vec(v):
    return "(" + " ".join(fmt(c) for c in v) + ")"


def write_dict(path, cls, loc, obj, body):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER.format(cls=cls, loc=loc, obj=obj) + body + "\n")


def internal_field(values, kind):
    """internalField entry: uniform when all equal, else a nonuniform list."""
    a = np.asarray(values, float)
    if kind == "scalar":
        if np.all(a == a.flat[0]):
            return f"uniform {fmt(a.flat[0])}"
        body = "\n".join(f"{v:.12g}" for v in a)
        return f"nonuniform List<scalar>\n{a.size}\n(\n{body}\n)"
    a = a.reshape(-1, 3)
    if np.all(a == a[0]):
        return f"uniform {vec(a[0])}"
    body = "\n".join(vec(r) for r in a)
    return f"nonuniform List<vector>\n{len(a)}\n(\n{body}\n)"


def boundary_condition(field_name, patch, alpha_name):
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
            "pressure": f"type prghPressure; p uniform {fmt(patch.p_Pa)}; value uniform 0;",
        }[k]
    if field_name == alpha_name:
        return {
            "wall": "type zeroGradient;",
            "slip": "type zeroGradient;",
            "atmosphere": "type inletOutlet; inletValue uniform 0; value uniform 0;",
            "outlet": "type inletOutlet; inletValue uniform 0; value uniform 0;",
            "pressure": (f"type inletOutlet; inletValue uniform {fmt(patch.inlet_alpha)}; "
                         f"value uniform {fmt(patch.inlet_alpha)};"),
        }[k]
    # epsf, Ksl, Us: the particles' fields, zero gradient everywhere
    return "type zeroGradient;"


def write_vol_field(case, name, cls, dims, internal, patches, alpha_name):
    bcs = "\n".join(f"    {p.name}\n    {{\n        {boundary_condition(name, p, alpha_name)}\n    }}"
                    for p in patches.values())
    body = (f"dimensions      {dims};\n\ninternalField   {internal};\n\n"
            f"boundaryField\n{{\n{bcs}\n}}\n")
    write_dict(case / "0" / name, cls, "0", name, body)


def write_block_mesh(case, size, n, patches):
    L = size
    v = [(0, 0, 0), (L[0], 0, 0), (L[0], L[1], 0), (0, L[1], 0),
         (0, 0, L[2]), (L[0], 0, L[2]), (L[0], L[1], L[2]), (0, L[1], L[2])]
    faces = {"xmin": "(0 4 7 3)", "xmax": "(1 2 6 5)", "ymin": "(0 1 5 4)",
             "ymax": "(3 7 6 2)", "zmin": "(0 3 2 1)", "zmax": "(4 5 6 7)"}
    bnd = []
    for face, p in patches.items():
        t = {"wall": "wall", "slip": "wall", "empty": "empty"}.get(p.kind, "patch")
        bnd.append(f"    {p.name}\n    {{\n        type {t};\n        faces ({faces[face]});\n    }}")
    body = ("convertToMeters 1;\n\nvertices\n(\n" + "\n".join("    " + vec(x) for x in v)
            + "\n);\n\nblocks\n(\n    hex (0 1 2 3 4 5 6 7) ("
            + " ".join(str(k) for k in n) + ") simpleGrading (1 1 1)\n);\n\nedges ();\n\n"
            + "boundary\n(\n" + "\n".join(bnd) + "\n);\n\nmergePatchPairs ();\n")
    write_dict(case / "system" / "blockMeshDict", "dictionary", "system", "blockMeshDict", body)


def write_system(case, fluid, end_time_s, write_interval_s, adjust_time_step, delta_t_s,
                 decompose_n):
    """system/: controlDict, fvSchemes, fvSolution, decomposeParDict."""
    write_control_dict(case, fluid, end_time_s, write_interval_s, adjust_time_step, delta_t_s)
    write_fv_schemes(case)
    write_fv_solution(case, fluid)
    write_decompose_par_dict(case, decompose_n)


def write_control_dict(case, fluid, end_time_s, write_interval_s, adjust_time_step, delta_t_s):
    cd = f"""application     debrisInterFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {fmt(end_time_s)};
deltaT          {fmt(delta_t_s)};
writeControl    adjustableRunTime;
writeInterval   {fmt(write_interval_s)};
purgeWrite      0;
writeFormat     ascii;
writePrecision  12;
writeCompression off;
timeFormat      general;
timePrecision   10;
runTimeModifiable no;
adjustTimeStep  {'yes' if adjust_time_step else 'no'};
maxCo           {fmt(fluid.max_co)};
maxAlphaCo      {fmt(fluid.max_alpha_co)};
maxDeltaT       {fmt(fluid.max_delta_t_s)};
"""
    write_dict(case / "system" / "controlDict", "dictionary", "system", "controlDict", cd)


def write_fv_schemes(case):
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
    write_dict(case / "system" / "fvSchemes", "dictionary", "system", "fvSchemes", fs)


def write_fv_solution(case, fluid):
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
        cAlpha          {fmt(fluid.c_alpha)};
        MULESCorr       no;
        nLimiterIter    {fluid.n_limiter_iter};
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       {fmt(fluid.alpha_tolerance)};
        relTol          0;
    }}
    p_rgh
    {{
        {psolver}
        tolerance       {fmt(fluid.p_tolerance)};
        relTol          {fmt(fluid.p_rel_tol)};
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
        tolerance       {fmt(fluid.u_tolerance)};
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
    write_dict(case / "system" / "fvSolution", "dictionary", "system", "fvSolution", fv)


def write_decompose_par_dict(case, decompose_n):
    n_procs = decompose_n[0] * decompose_n[1] * decompose_n[2]
    dp = f"""numberOfSubdomains {n_procs};
method          simple;
coeffs
{{
    n           ({decompose_n[0]} {decompose_n[1]} {decompose_n[2]});
}}
"""
    write_dict(case / "system" / "decomposeParDict", "dictionary", "system", "decomposeParDict", dp)


def write_constant(case, fluid, gravity):
    w, a = fluid.water, fluid.air
    tp = f"""phases          ({w.name} {a.name});

{w.name}
{{
    transportModel  Newtonian;
    nu              {fmt(w.mu_Pa_s / w.rho_kg_m3)};
    rho             {fmt(w.rho_kg_m3)};
}}

{a.name}
{{
    transportModel  Newtonian;
    nu              {fmt(a.mu_Pa_s / a.rho_kg_m3)};
    rho             {fmt(a.rho_kg_m3)};
}}

sigma           {fmt(fluid.surface_tension_N_m)};
"""
    write_dict(case / "constant" / "transportProperties", "dictionary", "constant",
           "transportProperties", tp)
    # read by interFoam only: debrisInterFoam is laminar by construction
    write_dict(case / "constant" / "turbulenceProperties", "dictionary", "constant",
           "turbulenceProperties", "simulationType  laminar;\n")
    write_dict(case / "constant" / "g", "uniformDimensionedVectorField", "constant", "g",
           f"dimensions      [0 1 -2 0 0 0 0];\nvalue           {vec(gravity)};\n")
    dp = (f"epsfMin         {fmt(fluid.eps_f_min)};\n"
          f"maxVelocity     {fmt(fluid.max_velocity_m_s)};\n"
          f"alphaBoundTolerance {fmt(fluid.alpha_bound_tolerance)};\n"
          f"pressureForm    {fluid.pressure_form};\n")
    write_dict(case / "constant" / "debrisProperties", "dictionary", "constant",
           "debrisProperties", dp)
