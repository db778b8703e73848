// alpha sub-cycles (interFoam's scheme: rhoPhi is the time average over the sub-cycles).
// MULES uses epsf^{n-1} as the old value in every sub-cycle, which is only right while epsf does
// not change during the fluid step: sub-cycling is refused when it does.
if (nAlphaSubCycles > 1)
{
    if (gMax(mag(epsf.primitiveField() - epsf.oldTime().primitiveField())()) > SMALL)
    {
        FatalErrorInFunction
            << "nAlphaSubCycles > 1 with a time-varying epsf is not supported;"
            << " set nAlphaSubCycles 1" << exit(FatalError);
    }

    const dimensionedScalar totalDeltaT = runTime.deltaT();
    surfaceScalarField rhoPhiSum
    (
        IOobject("rhoPhiSum", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar(rhoPhi.dimensions(), Zero)
    );

    for
    (
        subCycle<volScalarField> alphaSubCycle(alpha1, nAlphaSubCycles);
        !(++alphaSubCycle).end();
    )
    {
        #include "alphaEqn.H"
        rhoPhiSum += (runTime.deltaT()/totalDeltaT)*rhoPhi;
    }

    rhoPhi = rhoPhiSum;
}
else
{
    #include "alphaEqn.H"
}

rho == alpha1*rho1 + alpha2*rho2;
rhoEps == epsf*rho;
