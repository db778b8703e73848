// phi made to carry this step's d(epsf)/dt before the VOF step (see alphaEqn.H): the error
// taken out is the whole continuity error, the change of the DEM's rate since the step phi
// was solved for and the pressure solve's residual, so that alpha = 1 stays 1 to round-off.
// Solved only where that error would move alpha by more than matchContinuityTolerance.
{
    const volScalarField contErr("contErr", fvc::ddt(epsf) + fvc::div(phi));
    const scalar worst =
        gMax(mag(contErr.primitiveField())()/epsf.primitiveField())*runTime.deltaTValue();
    if (worst > matchContinuityTolerance)
    {
        wordList psiTypes(p_rgh.boundaryField().size(), zeroGradientFvPatchScalarField::typeName);
        forAll(p_rgh.boundaryField(), patchi)
        {
            if (p_rgh.boundaryField()[patchi].fixesValue())
            {
                psiTypes[patchi] = fixedValueFvPatchScalarField::typeName;
            }
        }
        volScalarField psi
        (
            IOobject("psiContinuity", runTime.timeName(), mesh),
            mesh,
            dimensionedScalar(phi.dimensions()/dimLength, Zero),
            psiTypes
        );
        fvScalarMatrix psiEqn(fvm::laplacian(psi) == contErr);
        if (psi.needReference())
        {
            psiEqn.setReference(pRefCell, 0.0);
        }
        psiEqn.solve(mesh.solver(p_rgh.select(true)));
        phi -= psiEqn.flux();
    }
}
