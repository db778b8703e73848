// Time step from the Courant limits (interFoam's rule: decrease at once, increase damped), then
// in coupled mode shortened so that the remaining coupling interval is a whole number of equal
// fluid steps and the last one lands on its target (couplingInterval::subStep). In coupled mode the Courant step dtFree is
// carried from step to step instead of the landed one, so that landing on short remainders does
// not ratchet the step down; standalone it follows interFoam exactly.
{
    if (adjustTimeStep)
    {
        const scalar dtBase = coupled ? dtFree : runTime.deltaTValue();
        const scalar coScale = dtBase/runTime.deltaTValue();   // Co scales with deltaT
        const scalar maxDeltaTFact =
            min(maxCo/(coScale*CoNum + SMALL), maxAlphaCo/(coScale*alphaCoNum + SMALL));
        const scalar deltaTFact = min(min(maxDeltaTFact, 1.0 + 0.1*maxDeltaTFact), 1.2);
        dtFree = min(deltaTFact*dtBase, maxDeltaT);
    }

    if (coupled)
    {
        runTime.setDeltaT(interval.subStep(runTime.value(), dtFree), false);
    }
    else if (adjustTimeStep)
    {
        runTime.setDeltaT(dtFree);
    }

    Info<< "deltaT = " << runTime.deltaTValue() << endl;
}
