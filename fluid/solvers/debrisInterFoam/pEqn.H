// Pressure correction. Continuity of the averaged mixture: div(phi) = -d(epsf)/dt, phi the
// face flux of epsf*U. Two forms of the predicted flux (createFields.H: cellVelocity):
//
// momentum (interFoam's, used when epsf = 1 and Ksl = 0 everywhere): interstitial flux from
//   rAU = 1/A interpolated to faces, U from the face forces; weighted by epsff.
//
// flux (wherever particles are): the face momentum balance is written for the superficial
//   velocity epsf*U, whose normal component is continuous across epsf and Ksl jumps:
//       (1/rAUf0 + Kf) phi/|Sf| = H_f + (rho/dt)_f phi^{n-1}/|Sf| - snGrad(p_rgh) + ...
//   (H_f: see below) with the drag resistance Kf = interpolate(Ksl/epsf) added in series to the inertial
//   conductance rAUf0 = interpolate(epsf/A0), A0 = A - Ksl. The drag carried by a face is then
//   the mean of its cells' drag Ksl*U (exact across a porous edge), the old flux enters as a
//   flux (no interpolation of old cell velocities), and the steady state does not depend on
//   deltaT. U is rebuilt from phi. With epsf = 1, Ksl = 0 the conductance is interFoam's rAUf.
{
    const volScalarField rAU("rAU", 1.0/UEqn.A());

    // Laplacian coefficient and predicted flux, set by either form below
    surfaceScalarField Dp
    (
        IOobject("Dp", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar(dimTime*dimVolume/dimMass, Zero)
    );
    surfaceScalarField phiHbyA
    (
        IOobject("phiHbyA", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar(phi.dimensions(), Zero)
    );
    tmp<volVectorField> tHbyA;
    tmp<surfaceScalarField> tphig;

    if (fluxVelocity)
    {
        const volScalarField A0("A0", UEqn.A() - Ksl);
        const surfaceScalarField rAUf0("rAUf0", fvc::interpolate(epsf/A0));
        Dp = rAUf0/(1.0 + rAUf0*fvc::interpolate(Ksl/epsf));

        // H = old-time momentum + drag source Ksl*Us + the rest (neighbour convection and
        // viscous terms). The rest is interpolated as a velocity, epsf*H/A0, as interFoam
        // interpolates H/A (a force interpolated across an air-water face would be applied
        // to the light side); the old momentum enters as the old face flux times the face's
        // rho/dt (harmonic, as in 1/rAUf0); the drag source as the face mean of Ksl*Us.
        const volVectorField Hrest
        (
            "Hrest",
            UEqn.H() - rhoEps.oldTime()*U.oldTime()/runTime.deltaT() - Ksl*Us
        );
        const surfaceScalarField rhoByDtf
        (
            "rhoByDtf",
            1.0/fvc::interpolate(runTime.deltaT()*epsf.oldTime()/rhoEps.oldTime())
        );

        phiHbyA =
            Dp
           *(
                (fvc::interpolate(epsf*Hrest/A0) & mesh.Sf())/rAUf0
              + (fvc::interpolate(Ksl*Us) & mesh.Sf())
              + rhoByDtf*phi.oldTime()
            );

        // where U is prescribed (walls, fixed inflow) the flux is what U says, as
        // constrainHbyA arranges in the momentum form
        surfaceScalarField::Boundary& phiHbyAbf = phiHbyA.boundaryFieldRef();
        forAll(U.boundaryField(), patchi)
        {
            if (!U.boundaryField()[patchi].assignable())
            {
                phiHbyAbf[patchi] =
                    epsff.boundaryField()[patchi]
                   *(U.boundaryField()[patchi] & mesh.Sf().boundaryField()[patchi]);
            }
        }

        tphig =
            Dp*(mixture.surfaceTensionForce() - ghf*fvc::snGrad(rho))*mesh.magSf();
    }
    else
    {
        const surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
        tHbyA = constrainHbyA(rAU*UEqn.H(), U, p_rgh);

        // interstitial flux; ddtCorr compares with the old interstitial flux phiU^{n-1}
        phiHbyA =
            epsff
           *(
                fvc::flux(tHbyA())
              + fvc::interpolate(rhoEps*rAU)*fvc::ddtCorr(U, phiU)
            );
        Dp = epsff*rAUf;

        tphig =
            epsff*(mixture.surfaceTensionForce() - ghf*fvc::snGrad(rho))*rAUf*mesh.magSf();
    }
    const surfaceScalarField& phig = tphig();

    if (p_rgh.needReference())
    {
        // closed domain: the net boundary flux must vanish
        adjustPhi(phiHbyA, U, p_rgh);
    }

    phiHbyA += phig;

    // fixedFluxPressure boundaries: gradient from the interstitial flux and conductance
    {
        const surfaceScalarField phiHbyAi(phiHbyA/epsff);
        const surfaceScalarField Dpi(Dp/epsff);
        constrainPressure(p_rgh, U, phiHbyAi, Dpi);
    }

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
                // superficial velocity reconstructed from the fluxes, over the cell's epsf
                U = fvc::reconstruct(phi)/epsf;
            }
            else
            {
                const surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
                U = tHbyA() + rAU*fvc::reconstruct((phig/epsff - p_rghEqn.flux()/epsff)/rAUf);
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
