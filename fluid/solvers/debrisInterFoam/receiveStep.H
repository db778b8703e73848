// Next message from the Python side: STOP, or a STEP with epsf, Ksl, Us and the target time.
// Field values are checked here so that a bad value gets reported back through the socket.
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
        const scalar now = runTime.value();
        if (!(data.targetTime > now + 1e-12*max(scalar(1), mag(now))))
        {
            coupling->fail
            (
                "STEP target time " + std::to_string(data.targetTime)
              + " is not after the current time " + std::to_string(now)
            );
        }
        forAll(data.epsf, celli)
        {
            const scalar e = data.epsf[celli];
            const scalar k = data.Ksl[celli];
            const vector& u = data.Us[celli];
            if (!(e > 0 && e <= 1.0 + 1e-12))
            {
                coupling->fail
                (
                    "epsf = " + std::to_string(e) + " in cell " + std::to_string(celli)
                  + ": allowed range is (0, 1]"
                );
            }
            if (!(k >= 0) || !std::isfinite(k))
            {
                coupling->fail
                (
                    "Ksl = " + std::to_string(k) + " in cell " + std::to_string(celli)
                  + ": must be finite and >= 0"
                );
            }
            if (!std::isfinite(u.x()) || !std::isfinite(u.y()) || !std::isfinite(u.z()))
            {
                coupling->fail("Us not finite in cell " + std::to_string(celli));
            }
            data.epsf[celli] = min(max(e, epsfMin), scalar(1));
        }

        if (runTime.endTime().value() < data.targetTime)
        {
            runTime.setEndTime(data.targetTime);
        }

        Ksl.primitiveFieldRef() = data.Ksl;
        Ksl.correctBoundaryConditions();
        Us.primitiveFieldRef() = data.Us;
        Us.correctBoundaryConditions();

        epsfStart = epsf.primitiveField();
        epsfEnd = data.epsf;
        if (data.flags & debrisCoupling::SET_EPSF)
        {
            // a new packing, not a motion: no d(epsf)/dt from the jump
            epsfStart = epsfEnd;
            epsf.primitiveFieldRef() = epsfEnd;
            epsf.correctBoundaryConditions();
            epsf.oldTime() = epsf;
            rhoEps = epsf*rho;
            rhoEps.oldTime() = rhoEps;
            epsff = fvc::interpolate(epsf);
            phiU = phi/epsff;
        }

        #include "particleZone.H"

        tStart = now;
        tTarget = data.targetTime;
        stepFlags = data.flags;
        intervalDone = false;
        firstInterval = false;
        nFluidSteps = 0;
        fluidWallSec = 0;
    }
}
