// Divergence watch: a non-finite or absurd velocity ends the run loudly (through the socket
// when coupled) instead of producing garbage for the DEM side.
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
}
