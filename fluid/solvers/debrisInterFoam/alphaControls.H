// MULES controls from fvSolution's "alpha.<phase>" entry (interFoam's names).
const dictionary& alphaControls = mesh.solverDict(alpha1.name());

const label nAlphaCorr(alphaControls.get<label>("nAlphaCorr"));
const label nAlphaSubCycles(alphaControls.get<label>("nAlphaSubCycles"));

// Only explicit MULES is implemented: the semi-implicit variant (MULESCorr) would need the
// epsf-weighted implicit predictor as well.
if (alphaControls.lookupOrDefault("MULESCorr", false))
{
    FatalIOErrorInFunction(alphaControls)
        << "MULESCorr yes is not supported by debrisInterFoam (explicit MULES only)"
        << exit(FatalIOError);
}
