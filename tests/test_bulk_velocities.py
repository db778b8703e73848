"""Tier 2: velocities read in bulk (sim.bulk, sim.engines.marks): a step after the mark, the
bodies' displacements / dt are their velocities, for grains bouncing under gravity with
Cundall damping and a fixed body; the marks land a step before each reader's run, for two
readers on different periods."""
import numpy as np
import pytest

pytest.importorskip("yade")


def test_marked_steps_read_every_velocity_in_bulk():
    import __main__
    from yade import O, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, InteractionLoop, \
        Ig2_Sphere_Sphere_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack, \
        NewtonIntegrator, PyRunner, utils
    from sim.bulk import BodyTable
    from sim.engines.marks import VelocityMarks
    O.reset()
    rng = np.random.default_rng(3)
    for k in range(60):
        O.bodies.append(utils.sphere(tuple(rng.uniform(0, 1, 3) + (0, 0.2 * k, 0)), 0.05))
    floor = O.bodies.append(utils.sphere((0.5, -1.0, 0.5), 0.8, fixed=True))
    for b in O.bodies:
        if b.id != floor:
            b.state.vel = tuple(rng.normal(size=3))

    class Accounting:                 # what VelocityMarks takes: something holding the table
        table = BodyTable()

    reads = []

    def reader(name):
        t = Accounting.table
        bulk = t.velocities_in_bulk()
        got = t.velocities(t.ids)
        exact = t._velocities_one_by_one(t.ids)
        reads.append((name, O.iter, bulk, float(np.abs(got - exact).max()), float(np.abs(exact).max())))

    readers = [PyRunner(command="_bulk_test_reader('a')", iterPeriod=7, label="reader_a"),
               PyRunner(command="_bulk_test_reader('b')", iterPeriod=11, label="reader_b")]
    marks = VelocityMarks(Accounting, ["reader_a", "reader_b"])
    __main__._bulk_test_reader, __main__._bulk_test_marks = reader, marks
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 *readers,
                 PyRunner(command="_bulk_test_marks()", iterPeriod=marks.first_period(readers), label="velocity_mark"),
                 NewtonIntegrator(gravity=(0, -9.81, 0), damping=0.3)]
    O.dt = 0.2 * utils.PWaveTimeStep()
    O.run(300, True)
    assert len(reads) == 300 // 7 + 300 // 11
    assert all(bulk for _, _, bulk, _, _ in reads)
    worst = max(d / v for _, _, _, d, v in reads)
    assert worst < 1e-9, worst
