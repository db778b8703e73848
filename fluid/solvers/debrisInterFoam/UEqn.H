// Momentum of the locally averaged mixture (model B with the full rho*g, SPEC "Fluid-particle
// forces"), with the viscous term in SPEC's form epsf div(tau), tau = mu (grad U + dev2(grad U^T)):
//   d(epsf rho U)/dt + div(rhoPhi U) - epsf div(tau)
//       = -grad p_rgh - gh grad rho + surface tension - Ksl (U - Us)
// epsf div(tau) = div(epsf tau) - grad(epsf) & tau: the divergence form is implicit in U (as in
// interFoam) and the correction, which vanishes where epsf is uniform, explicit.
// The drag -Ksl U is implicit (in A, hence in rAU: it damps the pressure flux as well) and
// Ksl Us explicit. With epsf = 1 and Ksl = 0 this is interFoam's laminar UEqn.
const volScalarField mu("mu", rho*mixture.nu());
const volScalarField muEps("muEps", epsf*mu);
const volTensorField gradU(fvc::grad(U));

fvVectorMatrix UEqn
(
    fvm::ddt(rhoEps, U)
  + fvm::div(rhoPhi, U)
  - fvm::laplacian(muEps, U)
  - fvc::div(muEps*dev2(T(gradU)))
  + (fvc::grad(epsf) & (mu*(gradU + dev2(T(gradU)))))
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
