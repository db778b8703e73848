// Pressure correction. Continuity of the averaged mixture: div(phi) = -d(epsf)/dt, phi the
// face flux of epsf*U. Two forms of the face momentum balance (createFields.H: pressureForm):
//
// interFoam form (every face; the only one when epsf = 1 and Ksl = 0 everywhere): interFoam's
//   interstitial flux from rAU = 1/A and ddtCorr, weighted by epsff; Laplacian epsff*rAUf.
//
// particle form (faces of the particle zone, particleZone.H: particle cells and the layers
//   around them): the balance is written for the superficial velocity epsf*U, whose normal
//   component is continuous across epsf and Ksl jumps,
//       (1/rAUf0 + Kf) phi/|Sf| = H_f + (rho/dt)_f phi^{n-1}/|Sf| - snGrad(p_rgh) + ...
//   with the drag resistance Kf = interpolate(Ksl/epsf) in series with the inertial
//   conductance rAUf0 = interpolate(epsf/A0), A0 = A - Ksl. A face then carries the mean of its
//   cells' drag Ksl*U (exact at a porous edge), the old flux enters as a flux, not as
//   interpolated old cell velocities, and the steady state does not depend on deltaT.
//
// Cell velocity: the interFoam form everywhere (rAU times the reconstructed face forces), then
//   overwritten in the particle zone (except in interface cells, 0.01 <= alpha <= 0.99) by the
//   superficial velocity rebuilt from the fluxes,
//   epsf*U = reconstruct(phi). Next to a packing the momentum form multiplies the steep
//   pressure gradient that balances the drag by the large rAU of the clear cell and leaves an
//   odd-even mode that face interpolation cannot see; away from particles it is kept because
//   it is interFoam's (a flux-rebuilt U everywhere slows a dam-break front by a quarter) and
//   ddtCorr ties it to the fluxes there.
{
    const volScalarField rAU("rAU", 1.0/UEqn.A());
    const surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
    const volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p_rgh));

    // interFoam form on every face: interstitial flux, ddtCorr against the old interstitial
    // flux phiU^{n-1}, weighted by epsff
    surfaceScalarField Dp("Dp", epsff*rAUf);
    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        epsff*(fvc::flux(HbyA) + fvc::interpolate(rhoEps*rAU)*fvc::ddtCorr(U, phiU))
    );
    surfaceScalarField phig
    (
        "phig",
        epsff*(mixture.surfaceTensionForce() - ghf*fvc::snGrad(rho))*rAUf*mesh.magSf()
    );

    // nothing to do for the particle form while no particles are in the fluid
    const bool anyParticles = particleForm && gMax(nearParticles.primitiveField()) > 0.5;

    if (anyParticles)
    {
        // particle form on faces touching zone level >= 2 (wf = 1)
        const surfaceScalarField wf
        (
            "wf",
            pos0(fvc::interpolate(nearParticles) - 1.25)
        );

        const volScalarField A0("A0", UEqn.A() - Ksl);
        const surfaceScalarField rAUf0("rAUf0", fvc::interpolate(epsf/A0));
        const surfaceScalarField DpP("DpP", rAUf0/(1.0 + rAUf0*fvc::interpolate(Ksl/epsf)));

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

        surfaceScalarField phiHbyAP
        (
            "phiHbyAP",
            DpP
           *(
                (fvc::interpolate(epsf*Hrest/A0) & mesh.Sf())/rAUf0
              + (fvc::interpolate(Ksl*Us) & mesh.Sf())
              + rhoByDtf*phi.oldTime()
            )
        );

        // where U is prescribed (walls, fixed inflow) the flux is what U says, as
        // constrainHbyA arranges in the interFoam form
        surfaceScalarField::Boundary& phiHbyAPbf = phiHbyAP.boundaryFieldRef();
        forAll(U.boundaryField(), patchi)
        {
            if (!U.boundaryField()[patchi].assignable())
            {
                phiHbyAPbf[patchi] =
                    epsff.boundaryField()[patchi]
                   *(U.boundaryField()[patchi] & mesh.Sf().boundaryField()[patchi]);
            }
        }

        const surfaceScalarField phigP
        (
            "phigP",
            DpP*(mixture.surfaceTensionForce() - ghf*fvc::snGrad(rho))*mesh.magSf()
        );

        Dp = wf*DpP + (1.0 - wf)*Dp;
        phiHbyA = wf*phiHbyAP + (1.0 - wf)*phiHbyA;
        phig = wf*phigP + (1.0 - wf)*phig;
    }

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

            // momentum form: U from the face forces, (phig - pressure flux)/Dp per face
            U = HbyA + rAU*fvc::reconstruct((phig - p_rghEqn.flux())/Dp);

            if (anyParticles)
            {
                // in the particle zone: superficial velocity rebuilt from the fluxes, except in
                // interface cells (0.01 <= alpha <= 0.99), where the momentum form's density
                // weighting is needed (a flux-rebuilt U at a free surface inside a packing
                // feeds spurious currents: 5x larger in test_fluid_hydrostatic)
                const volVectorField Uflux(fvc::reconstruct(phi)/epsf);
                const scalar alphaPureBand = 0.49;
                forAll(U, celli)
                {
                    if
                    (
                        nearParticles[celli] > 0.5     // level >= 1
                     && mag(alpha1[celli] - 0.5) > alphaPureBand
                    )
                    {
                        U[celli] = Uflux[celli];
                    }
                }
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
