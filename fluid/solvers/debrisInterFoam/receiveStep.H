// Next message from the Python side: STOP (stopRequested), or a STEP: its fields checked (a bad
// value is reported back through the socket), Ksl and Us set, and the next interval begun
// towards the STEP's epsf and target time.
bool stopRequested = false;
{
    debrisCoupling::stepData data;
    uint32_t stopFlags = 0;

    if (!coupling->receive(data, stopFlags))
    {
        if (stopFlags & debrisCoupling::WRITE_FIELDS)
        {
            runTime.writeNow();
        }
        coupling->sendBye();
        stopRequested = true;
    }
    else
    {
        coupling->checkStep(data, runTime.value(), epsfMin);

        if (runTime.endTime().value() < data.targetTime)
        {
            runTime.setEndTime(data.targetTime);
        }

        Ksl.primitiveFieldRef() = data.Ksl;
        Ksl.correctBoundaryConditions();
        Us.primitiveFieldRef() = data.Us;
        Us.correctBoundaryConditions();

        // SET_EPSF: a new packing, not a motion: no d(epsf)/dt from the jump
        const bool jump = data.flags & debrisCoupling::SET_EPSF;
        interval.begin
        (
            runTime.value(), epsf.primitiveField(), data.epsf, data.targetTime, data.flags, !jump
        );
        if (jump)
        {
            epsf.primitiveFieldRef() = data.epsf;
            epsf.correctBoundaryConditions();
            epsf.oldTime() = epsf;
            rhoEps = epsf*rho;
            rhoEps.oldTime() = rhoEps;
            epsff = fvc::interpolate(epsf);
            phiU = phi/epsff;
        }

        #include "particleZone.H"
    }
}
