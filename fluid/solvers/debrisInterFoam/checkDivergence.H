// Divergence watch: a non-finite or absurd velocity, or alpha out of its bounds, ends the run
// loudly (through the socket when coupled) instead of producing garbage for the DEM side.
{
    const scalar Umax = gMax(mag(U.primitiveField())());
    const scalar alphaMin = gMin(alpha1.primitiveField());
    const scalar alphaMax = gMax(alpha1.primitiveField());
    if (!std::isfinite(Umax) || Umax > maxVelocity || !std::isfinite(alphaMin + alphaMax))
    {
        const std::string msg =
            "diverged at t = " + std::to_string(runTime.value())
          + ": max|U| = " + std::to_string(Umax) + " m/s (limit "
          + std::to_string(maxVelocity) + "), alpha in [" + std::to_string(alphaMin)
          + ", " + std::to_string(alphaMax) + "]";
        if (coupling.valid())
        {
            coupling->fail(msg);
        }
        FatalErrorInFunction << msg.c_str() << exit(FatalError);
    }
    // alpha leaving [0, 1] by more than alphaBoundTolerance is an error, not a silent drift
    if (alphaMin < -alphaBoundTolerance || alphaMax > 1.0 + alphaBoundTolerance)
    {
        const bool high = alphaMax - 1.0 > -alphaMin;
        label celli = -1;
        scalar worst = high ? -GREAT : GREAT;
        forAll(alpha1, i)
        {
            if (high ? alpha1[i] > worst : alpha1[i] < worst)
            {
                worst = alpha1[i];
                celli = i;
            }
        }
        std::string msg =
            "alpha left [0, 1] at t = " + std::to_string(runTime.value())
          + ": alpha in [" + std::to_string(alphaMin) + ", " + std::to_string(alphaMax)
          + "] (tolerance " + std::to_string(alphaBoundTolerance) + ")";
        if (celli >= 0)     // this processor's worst cell (the global extreme may be elsewhere)
        {
            const vector& c = mesh.C()[celli];
            msg += "; alpha = " + std::to_string(worst) + " in cell " + std::to_string(celli)
              + " at (" + std::to_string(c.x()) + " " + std::to_string(c.y()) + " "
              + std::to_string(c.z()) + ")";
        }
        runTime.writeNow();     // the fields it stopped on, for the post-mortem
        msg += "; fields written at that time";
        if (coupling.valid())
        {
            coupling->fail(msg);
        }
        FatalErrorInFunction << msg.c_str() << exit(FatalError);
    }
}
