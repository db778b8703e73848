"""The engines a scene adds beside YADE's own (each a PyRunner by label, ``sim.build``):

    breakage.BondBreakage        Eq. 22's combined criterion, each bond on its own schedule
    relaxation.KineticDamping    dynamic relaxation's stops at kinetic-energy peaks
    relaxation.StaticCheck       pauses the run once it is at rest
    removal.DebrisAccounting     grains leaving through F3 / F4, the mass accounting
    coupling.FluidCoupling       the exchange with the OpenFOAM solver
    drag_response.DragResponse   the drag's response to each body's velocity, every step
                                 (YADE LinearDragEngines, one per level; coupling.drag_response)
    watchdog.Watchdog            stops a run going wrong, naming what, where and when
    marks.VelocityMarks          a step before each velocity read, so that it is read in bulk

An engine that keeps state between steps gives it as ``state()`` (picklable) and takes it
back with ``restore(state)``; ``sim.checkpoint`` saves and restores them through these alone.
"""
