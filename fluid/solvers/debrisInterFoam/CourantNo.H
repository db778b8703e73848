// Courant numbers on the interstitial velocity: sum|phi|/(epsf V), phi being the flux of epsf*U.
// This is the ratio MULES' boundedness depends on (outflow of a cell against its fluid volume).
scalar CoNum = 0.0;
scalar meanCoNum = 0.0;
scalar alphaCoNum = 0.0;
scalar meanAlphaCoNum = 0.0;

if (mesh.nInternalFaces())
{
    const scalarField sumPhi
    (
        fvc::surfaceSum(mag(phi))().primitiveField()/epsf.primitiveField()
    );
    const scalarField sumPhiInterface
    (
        mixture.nearInterface()().primitiveField()*sumPhi
    );

    CoNum = 0.5*gMax(sumPhi/mesh.V().field())*runTime.deltaTValue();
    meanCoNum = 0.5*(gSum(sumPhi)/gSum(mesh.V().field()))*runTime.deltaTValue();
    alphaCoNum = 0.5*gMax(sumPhiInterface/mesh.V().field())*runTime.deltaTValue();
    meanAlphaCoNum =
        0.5*(gSum(sumPhiInterface)/gSum(mesh.V().field()))*runTime.deltaTValue();
}

Info<< "Courant Number mean: " << meanCoNum << " max: " << CoNum << nl
    << "Interface Courant Number mean: " << meanAlphaCoNum << " max: " << alphaCoNum << endl;
