// Exchange fields must be physical: 0 < epsfMin <= epsf <= 1, Ksl >= 0, all finite.
{
    forAll(epsf, celli)
    {
        const scalar e = epsf[celli];
        if (!std::isfinite(e) || e > 1.0 + 1e-12 || e <= 0)
        {
            FatalErrorInFunction
                << "epsf = " << e << " in cell " << celli << ": allowed range is (0, 1]"
                << exit(FatalError);
        }
        epsf[celli] = max(e, epsfMin);
    }
    forAll(Ksl, celli)
    {
        if (!std::isfinite(Ksl[celli]) || Ksl[celli] < 0)
        {
            FatalErrorInFunction
                << "Ksl = " << Ksl[celli] << " in cell " << celli << ": must be >= 0"
                << exit(FatalError);
        }
        const vector& u = Us[celli];
        if (!std::isfinite(u.x()) || !std::isfinite(u.y()) || !std::isfinite(u.z()))
        {
            FatalErrorInFunction
                << "Us = " << u << " in cell " << celli << ": must be finite"
                << exit(FatalError);
        }
    }
    epsf.correctBoundaryConditions();
    Ksl.correctBoundaryConditions();
    Us.correctBoundaryConditions();
}
