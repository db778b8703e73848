"""Tier 1 and 2: ``sim.run.heap_frozen`` keeps the objects made before it out of Python's cyclic
collector (and gives them back after), still collects what is made inside, and ``run`` steps
the scene inside it."""
import gc
import weakref

import pytest

from sim.run import heap_frozen


class Node:
    pass


def test_objects_made_before_are_frozen_and_given_back():
    before = Node()
    with heap_frozen():
        assert not any(o is before for o in gc.get_objects())
        inside = Node()
        inside.self = inside               # a cycle only the collector frees
        gone = weakref.ref(inside)
        del inside
        gc.collect()
        assert gone() is None
    assert gc.get_freeze_count() == 0
    assert any(o is before for o in gc.get_objects())


def test_run_steps_with_the_heap_frozen(tmp_path):
    pytest.importorskip("yade")
    import __main__
    from yade import O, PyRunner
    from sim import debris_impact
    from sim.build import build
    from sim.run import run
    params = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["test"], "preset": "test",
              "out_dir": str(tmp_path), "end_time_s": 0.002}
    built = build(debris_impact.scene_from_params(params))
    __main__._frozen_counts = []
    O.engines = O.engines + [PyRunner(iterPeriod=1, command="_frozen_counts.append(__import__('gc').get_freeze_count())")]
    run(built, progress=False)
    assert __main__._frozen_counts and min(__main__._frozen_counts) > 0
    assert gc.get_freeze_count() == 0
