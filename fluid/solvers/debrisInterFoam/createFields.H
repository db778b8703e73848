// Fields of debrisInterFoam. Construction order matters: epsf before phi (phi is the flux of
// epsf*U), mixture before rho, rho before p (p = p_rgh + rho*gh), gh before setRefCell.

Info<< "Reading field p_rgh\n" << endl;
volScalarField p_rgh
(
    IOobject("p_rgh", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field U (interstitial fluid velocity)\n" << endl;
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

// Solver settings that are not OpenFOAM's own (optional file, written by fluid/case.py)
IOdictionary debrisProperties
(
    IOobject
    (
        "debrisProperties", runTime.constant(), mesh,
        IOobject::READ_IF_PRESENT, IOobject::NO_WRITE
    )
);
const scalar epsfMin(debrisProperties.lookupOrDefault<scalar>("epsfMin", 0.05));
const scalar maxVelocity(debrisProperties.lookupOrDefault<scalar>("maxVelocity", 1e3));
const scalar alphaBoundTolerance(debrisProperties.lookupOrDefault<scalar>("alphaBoundTolerance", 1e-6));
// the alpha change a step's continuity error may cause before phi is matched (matchContinuity.H)
const scalar matchContinuityTolerance(1e-3*alphaBoundTolerance);

// Fluid volume fraction: 1 without particles. Read from 0/ if present (standalone runs with a
// fixed porous region), replaced every coupling step in coupled mode.
Info<< "Reading/creating field epsf (fluid volume fraction)\n" << endl;
volScalarField epsf
(
    IOobject("epsf", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar("one", dimless, 1.0),
    zeroGradientFvPatchScalarField::typeName
);
epsf.oldTime();          // keep epsf^{n-1}: MULES and ddt(epsf) need it

// Drag coefficient per unit volume, Ksl >= 0 [kg/m^3/s], and the particles' mean velocity
Info<< "Reading/creating fields Ksl, Us (particle drag)\n" << endl;
volScalarField Ksl
(
    IOobject("Ksl", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar("zero", dimDensity/dimTime, 0.0),
    zeroGradientFvPatchScalarField::typeName
);
volVectorField Us
(
    IOobject("Us", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    mesh,
    dimensionedVector("zero", dimVelocity, Zero),
    zeroGradientFvPatchVectorField::typeName
);

#include "checkExchangeFields.H"

// Form of the pressure equation (pEqn.H): "interFoam" exactly, "particle" (superficial face
// balance, U from the fluxes near particles), "auto": particle in coupled mode or when the start
// fields hold particles (epsf < 1 or Ksl > 0 somewhere), interFoam otherwise.
const word pressureForm(debrisProperties.lookupOrDefault<word>("pressureForm", "auto"));
if (pressureForm != "auto" && pressureForm != "particle" && pressureForm != "interFoam")
{
    FatalIOErrorInFunction(debrisProperties)
        << "pressureForm " << pressureForm << ": valid choices are auto, particle, interFoam"
        << exit(FatalIOError);
}
const bool particleForm
(
    pressureForm == "particle"
 || (
        pressureForm == "auto"
     && (
            args.found("coupled")
         || gMin(epsf.primitiveField()) < 1.0
         || gMax(Ksl.primitiveField()) > 0.0
        )
    )
);
Info<< "Pressure equation in the " << (particleForm ? "particle" : "interFoam") << " form"
    << nl << endl;

// Particle zone levels 0..3 (particleZone.H)
volScalarField nearParticles
(
    IOobject("nearParticles", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("zero", dimless, 0.0),
    zeroGradientFvPatchScalarField::typeName
);
#include "particleZone.H"

surfaceScalarField epsff("epsff", fvc::interpolate(epsf));

// phi: face flux of epsf*U (what continuity, alpha and momentum transport use)
Info<< "Reading/calculating face flux field phi\n" << endl;
surfaceScalarField phi
(
    IOobject("phi", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    epsff*fvc::flux(U)
);

// phiU = phi/epsff, the interstitial face flux; only its old-time value is used (ddtCorr)
surfaceScalarField phiU
(
    IOobject("phiU", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    phi/epsff
);
phiU.oldTime();
phi.oldTime();           // flux mode carries the old flux into phiHbyA

Info<< "Reading transportProperties\n" << endl;
immiscibleIncompressibleTwoPhaseMixture mixture(U, phi);

volScalarField& alpha1(mixture.alpha1());
volScalarField& alpha2(mixture.alpha2());

const dimensionedScalar& rho1 = mixture.rho1();
const dimensionedScalar& rho2 = mixture.rho2();

volScalarField rho
(
    IOobject("rho", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT),
    alpha1*rho1 + alpha2*rho2
);
rho.oldTime();

// epsf*rho, the mass per unit volume in ddt(epsf*rho, U); old time kept
volScalarField rhoEps
(
    IOobject("rhoEps", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    epsf*rho
);
rhoEps.oldTime();

// Mass flux rho*phi, rebuilt from the limited alpha flux after each alpha solve
surfaceScalarField rhoPhi
(
    IOobject("rhoPhi", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    fvc::interpolate(rho)*phi
);

// alpha flux of the last MULES solve (phi*alpha plus the limited compression flux)
surfaceScalarField alphaPhi10
(
    IOobject("alphaPhi0", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    phi*fvc::interpolate(alpha1)
);

#include "readGravitationalAcceleration.H"
#include "readhRef.H"
#include "gh.H"

volScalarField p
(
    IOobject("p", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    p_rgh + rho*gh
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, p_rgh, pimple.dict(), pRefCell, pRefValue);

if (p_rgh.needReference())
{
    p += dimensionedScalar("p", p.dimensions(), pRefValue - getRefCellValue(p, pRefCell));
    p_rgh = p - rho*gh;
}

mesh.setFluxRequired(p_rgh.name());
mesh.setFluxRequired("psiContinuity");    // matchContinuity.H
mesh.setFluxRequired(alpha1.name());
