// Pressure correction. Continuity of the averaged mixture: div(phi) = -d(epsf)/dt with
// phi = epsff*(interstitial face flux). The interstitial predicted flux is built as in interFoam
// and weighted by epsff, hence the Laplacian coefficient epsff*rAUf.
{
    const volScalarField rAU("rAU", 1.0/UEqn.A());
    const surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));

    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p_rgh));

    // Interstitial flux; ddtCorr compares with the old interstitial flux phiU^{n-1}
    surfaceScalarField phiHbyAi
    (
        "phiHbyAi",
        fvc::flux(HbyA) + fvc::interpolate(rhoEps*rAU)*fvc::ddtCorr(U, phiU)
    );

    if (p_rgh.needReference())
    {
        // closed domain: the net boundary flux must vanish
        adjustPhi(phiHbyAi, U, p_rgh);
    }

    const surfaceScalarField phig
    (
        (mixture.surfaceTensionForce() - ghf*fvc::snGrad(rho))*rAUf*mesh.magSf()
    );

    phiHbyAi += phig;

    // fixedFluxPressure boundaries: set from the interstitial flux and rAUf (before weighting)
    constrainPressure(p_rgh, U, phiHbyAi, rAUf);

    surfaceScalarField phiHbyA("phiHbyA", epsff*phiHbyAi);
    const surfaceScalarField Dp("Dp", epsff*rAUf);
    const volScalarField dEpsfdt("dEpsfdt", fvc::ddt(epsf));

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix p_rghEqn
        (
            fvm::laplacian(Dp, p_rgh) == fvc::div(phiHbyA) + dEpsfdt
        );

        p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));

        p_rghEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = phiHbyA - p_rghEqn.flux();
            phiU = phi/epsff;

            p_rgh.relax();

            // reconstruct the interstitial velocity from the interstitial face forces
            U = HbyA + rAU*fvc::reconstruct((phig - p_rghEqn.flux()/epsff)/rAUf);
            U.correctBoundaryConditions();
        }
    }

    #include "continuityErrs.H"

    p == p_rgh + rho*gh;

    if (p_rgh.needReference())
    {
        p += dimensionedScalar("p", p.dimensions(), pRefValue - getRefCellValue(p, pRefCell));
        p_rgh = p - rho*gh;
    }
}
