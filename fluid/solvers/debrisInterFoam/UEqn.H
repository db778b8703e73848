// Momentum of the locally averaged mixture (model B with the full rho*g, SPEC "Fluid-particle
// forces"):
//   d(epsf rho U)/dt + div(rhoPhi U) - div(epsf mu (grad U + dev2(grad U^T)))
//       = -grad p_rgh - gh grad rho + surface tension - Ksl (U - Us)
// The drag -Ksl U is implicit (in A, hence in rAU: it damps the pressure flux as well) and
// Ksl Us explicit. With epsf = 1 and Ksl = 0 this is interFoam's laminar UEqn.
const volScalarField muEps("muEps", epsf*rho*mixture.nu());

fvVectorMatrix UEqn
(
    fvm::ddt(rhoEps, U)
  + fvm::div(rhoPhi, U)
  - fvm::laplacian(muEps, U)
  - fvc::div(muEps*dev2(T(fvc::grad(U))))
  + fvm::Sp(Ksl, U)
 ==
    Ksl*Us
);

UEqn.relax();

if (pimple.momentumPredictor())
{
    solve
    (
        UEqn
     ==
        fvc::reconstruct
        (
            (
                mixture.surfaceTensionForce()
              - ghf*fvc::snGrad(rho)
              - fvc::snGrad(p_rgh)
            )*mesh.magSf()
        )
    );
}
