// Pressure correction. Continuity of the averaged mixture: div(phi) = -d(epsf)/dt with
// phi = epsff*(interstitial face flux). The interstitial predicted flux is built as in interFoam
// and weighted by epsff, hence the Laplacian coefficient epsff*rAUf.
{
    const volScalarField rAU("rAU", 1.0/UEqn.A());
    const surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));

    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p_rgh));

    // Interstitial predicted flux. The old-time momentum in HbyA, rAU*rhoEps^{n-1}*U^{n-1}/dt,
    // reaches the faces by interpolation; the correction replaces it by the old face flux.
    // Momentum mode: interFoam's limited ddtCorr. Flux mode: the full replacement, since the
    // flux-reconstructed U^{n-1} legitimately differs from phiU^{n-1} at epsf jumps and a
    // partial correction would make the steady state depend on deltaT.
    surfaceScalarField phiHbyAi
    (
        "phiHbyAi",
        fluxVelocity
      ? fvc::flux(HbyA)
      + fvc::interpolate(rhoEps.oldTime()*rAU)/runTime.deltaT()
       *(phiU.oldTime() - fvc::flux(U.oldTime()))
      : fvc::flux(HbyA) + fvc::interpolate(rhoEps*rAU)*fvc::ddtCorr(U, phiU)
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

            if (fluxVelocity)
            {
                // Cell velocity from the face fluxes: the superficial velocity epsf*U is what
                // is continuous across epsf and Ksl jumps; reconstruct it, divide by the
                // cell's own epsf. The momentum form below leaves an undamped odd-even mode
                // in U next to such jumps (face interpolation cannot see it).
                U = fvc::reconstruct(phi)/epsf;
            }
            else
            {
                // interFoam's: the interstitial velocity from the interstitial face forces
                U = HbyA + rAU*fvc::reconstruct((phig - p_rghEqn.flux()/epsff)/rAUf);
            }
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
