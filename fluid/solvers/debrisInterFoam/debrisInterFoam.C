/*---------------------------------------------------------------------------*\
Application
    debrisInterFoam

Description
    Two incompressible, isothermal, immiscible fluids (water and air) by VOF with MULES, in the
    locally averaged form of a CFD-DEM model: the fluid occupies the volume fraction epsf of a
    cell, the rest being grains, which exchange momentum with the fluid by drag only.

        div(phi)                                  = -d(epsf)/dt
        d(epsf alpha)/dt + div(phi alpha)         = 0
        d(epsf rho U)/dt + div(rho phi U) - epsf div(tau)
                                                  = -grad p + rho g - Ksl (U - Us)

    with phi the face flux of epsf*U, tau = mu (grad U + dev2(grad U^T)) in SPEC's Eq. 7
    form epsf div(tau) (not div(epsf tau): they differ by grad(epsf) & tau), rho g the full
    mixture weight (SPEC "Fluid-particle forces": the reaction of buoyancy plus epsf rho g),
    Ksl >= 0 the drag coefficient per unit volume and Us the particles' mean velocity in the
    cell. epsf = 1, Ksl = 0 is interFoam. In coupled mode the interval between two exchanges
    is a couplingInterval (couplingInterval.H): its state is that object's.

    Standalone: epsf, Ksl, Us read from the start time directory if present (else 1, 0, 0).
    Coupled (-coupled <socket>): connects to a Unix socket opened by the Python side
    (fluid/client.py), sends the mesh, then per coupling step receives epsf, Ksl, Us and a target
    time, advances to exactly that time and sends back U, alpha, p, p_rgh, grad p. The protocol
    is fluid/PROTOCOL.md; the Info log stays on stdout and never touches the socket.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "CMULES.H"
#include "subCycle.H"
#include "immiscibleIncompressibleTwoPhaseMixture.H"
#include "pimpleControl.H"
#include "zeroGradientFvPatchFields.H"
#include "fixedValueFvPatchFields.H"
#include "clockValue.H"
#include "debrisCoupling.H"
#include "couplingInterval.H"

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Locally averaged two-phase VOF solver for CFD-DEM coupling (epsf, Ksl, Us)"
    );
    argList::addOption
    (
        "coupled", "socket", "Run coupled through the Unix domain socket at this path"
    );
    argList::addOption
    (
        "couplingTimeout", "seconds",
        "Give up when the Python side sends nothing for this long (default: wait)"
    );

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "createTimeControls.H"
    #include "initContinuityErrs.H"
    #include "createFields.H"

    const bool coupled = args.found("coupled");
    autoPtr<debrisCoupling> coupling;

    couplingInterval interval(runTime.value(), epsf.primitiveField());

    #include "readTimeControls.H"
    scalar maxAlphaCo(runTime.controlDict().get<scalar>("maxAlphaCo"));
    {
        #include "CourantNo.H"
        #include "setInitialDeltaT.H"
    }
    scalar dtFree = runTime.deltaTValue();

    if (coupled)
    {
        coupling.reset
        (
            new debrisCoupling
            (
                mesh,
                args.get<fileName>("coupled"),
                args.lookupOrDefault<scalar>("couplingTimeout", 0)
            )
        );
        coupling->sendHello(runTime.value());
    }

    Info<< "\nStarting time loop\n" << endl;

    while (true)
    {
        if (coupled)
        {
            if (interval.waiting())
            {
                // The result goes out before any writing: the DEM side waits for it
                if (interval.resultOwed())
                {
                    const volVectorField gradp("gradp", fvc::grad(p));
                    coupling->sendResult
                    (
                        runTime.value(), interval.nFluidSteps(), interval.fluidWallSec(),
                        U, alpha1, p, p_rgh, gradp
                    );
                    if (interval.flags() & debrisCoupling::WRITE_FIELDS)
                    {
                        runTime.writeNow();
                    }
                }
                #include "receiveStep.H"
                if (stopRequested)
                {
                    break;
                }
            }
        }
        else if (!runTime.run())
        {
            break;
        }

        const clockValue stepClock(true);

        #include "readTimeControls.H"
        maxAlphaCo = runTime.controlDict().get<scalar>("maxAlphaCo");
        #include "CourantNo.H"
        #include "setDeltaT.H"

        // ++runTime stores the old-time levels (epsf, rho, rhoEps, phi, phiU, alpha, U): every
        // update of those fields below must come after it
        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        if (coupled)
        {
            if (interval.landing())
            {
                // land exactly: the sum of the equal sub-steps may differ in the last bit
                runTime.setTime(interval.target(), runTime.timeIndex());
            }
            // epsf at the new time; its old level is the previous sub-step's value
            epsf.primitiveFieldRef() = interval.epsfAt(runTime.value());
            epsf.correctBoundaryConditions();
        }
        epsff = fvc::interpolate(epsf);

        while (pimple.loop())
        {
            #include "alphaControls.H"
            #include "alphaEqnSubCycle.H"

            mixture.correct();

            #include "UEqn.H"

            while (pimple.correct())
            {
                #include "pEqn.H"
            }
        }

        #include "checkDivergence.H"

        runTime.write();

        if (coupled)
        {
            interval.stepDone(stepClock.elapsed());
        }

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}
