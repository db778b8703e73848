// nearParticles, the particle zone as a level: 4 in particle cells (Ksl > 0 or epsf < 1), 3, 2
// and 1 in the first three layers of face neighbours around them (across processor boundaries
// too), 0 elsewhere. pEqn.H uses the particle form on faces touching level >= 2 and rebuilds U
// from the fluxes in cells of level >= 1. Why three layers: linearUpwind convection reaches two
// cells, so the H of the first two layers feels the velocity jump at a packing's edge; the
// interFoam-form flux of a face must not use such an H (it would bend the pressure there), and
// the interFoam cells must meet the zone across interFoam-form faces, whose ddtCorr keeps their
// momentum-form U tied to the fluxes. Recomputed whenever epsf or Ksl change.
{
    scalarField& np = nearParticles.primitiveFieldRef();
    forAll(np, celli)
    {
        np[celli] = (Ksl[celli] > 0 || epsf[celli] < 1.0 - 1e-9) ? 4.0 : 0.0;
    }

    const labelUList& own = mesh.owner();
    const labelUList& nei = mesh.neighbour();

    for (label layer = 0; layer < 3; ++layer)
    {
        nearParticles.correctBoundaryConditions();   // processor neighbours' values
        const scalarField before(np);
        forAll(own, facei)
        {
            const label o = own[facei];
            const label n = nei[facei];
            np[o] = max(np[o], before[n] - 1.0);
            np[n] = max(np[n], before[o] - 1.0);
        }
        forAll(nearParticles.boundaryField(), patchi)
        {
            const fvPatchScalarField& pf = nearParticles.boundaryField()[patchi];
            if (pf.coupled())
            {
                const scalarField other(pf.patchNeighbourField());
                const labelUList& fc = pf.patch().faceCells();
                forAll(fc, i)
                {
                    np[fc[i]] = max(np[fc[i]], other[i] - 1.0);
                }
            }
        }
    }
    nearParticles.correctBoundaryConditions();
}
