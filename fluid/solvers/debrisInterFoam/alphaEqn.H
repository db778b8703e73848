// VOF transport in the locally averaged, conservative form
//     d(epsf*alpha)/dt + div(phi*alpha) = 0,   phi = flux of epsf*U,
// solved by explicit MULES with epsf in the place of MULES' "rho"; its limiter bounds alpha in
// [0, 1] provided div(phi) = -d(epsf)/dt. phi is the previous step's pressure solve's, which
// balanced that step's d(epsf)/dt: where the DEM's rate changes (the first step of an
// exchange interval) the two differ, and a full cell would fill past alpha = 1. phi is then
// made to carry this step's d(epsf)/dt first, by the potential flux that takes out the
// continuity error contErr = d(epsf)/dt + div(phi) (the change of rate, and the pressure
// solve's residual, which interFoam leaves in its alpha):
//     lap(psi) = contErr,   phi -= flux(grad psi)
// (psi fixed at 0 where p_rgh is fixed, zero gradient elsewhere), so the water stays conserved
// to round-off and alpha = 1 stays 1. The interface compression flux is interFoam's.
{
    #include "matchContinuity.H"
    // the correction may turn a face's flux: inletOutlet values follow the flux they now see
    // (a stale inflow value on a face that now flows out lets the volume leave without water)
    alpha1.correctBoundaryConditions();
    alpha2 = 1.0 - alpha1;

    const word alphaScheme("div(phi,alpha)");
    const word alpharScheme("div(phirb,alpha)");

    // Compression velocity |phi|/|Sf|*cAlpha; no compression across non-coupled boundary faces
    surfaceScalarField phic(mixture.cAlpha()*mag(phi/mesh.magSf()));
    surfaceScalarField::Boundary& phicBf = phic.boundaryFieldRef();
    forAll(phicBf, patchi)
    {
        if (!phicBf[patchi].coupled())
        {
            phicBf[patchi] == 0;
        }
    }

    for (label aCorr = 0; aCorr < nAlphaCorr; ++aCorr)
    {
        // nHatf depends on the current alpha1: rebuild the compression flux each corrector
        surfaceScalarField phir(phic*mixture.nHatf());

        alphaPhi10 =
            fvc::flux(phi, alpha1, alphaScheme)
          + fvc::flux(-fvc::flux(-phir, alpha2, alpharScheme), alpha1, alpharScheme);

        MULES::explicitSolve
        (
            epsf,
            alpha1,
            phi,
            alphaPhi10,
            zeroField(),
            zeroField(),
            oneField(),
            zeroField()
        );

        alpha2 = 1.0 - alpha1;
        mixture.correct();
    }

    // Mass flux consistent with the alpha flux: d(epsf*rho)/dt + div(rhoPhi) = 0
    rhoPhi = alphaPhi10*(rho1 - rho2) + phi*rho2;

    Info<< "Phase-1 volume fraction = "
        << alpha1.weightedAverage(mesh.Vsc()).value()
        << "  water volume = " << gSum(epsf.primitiveField()*alpha1.primitiveField()*mesh.V())
        << "  Min(" << alpha1.name() << ") = " << min(alpha1).value()
        << "  Max(" << alpha1.name() << ") = " << max(alpha1).value()
        << endl;
}
