// Continuity error of the averaged mixture, div(phi) + d(epsf)/dt, volume-weighted
{
    const volScalarField contErr(fvc::div(phi) + fvc::ddt(epsf));

    const scalar sumLocalContErr =
        runTime.deltaTValue()*mag(contErr)().weightedAverage(mesh.V()).value();
    const scalar globalContErr =
        runTime.deltaTValue()*contErr.weightedAverage(mesh.V()).value();
    cumulativeContErr += globalContErr;

    Info<< "time step continuity errors : sum local = " << sumLocalContErr
        << ", global = " << globalContErr
        << ", cumulative = " << cumulativeContErr << endl;
}
