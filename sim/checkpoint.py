"""Checkpoint and resume: YADE's ``O.save`` for the scene (bodies, bonds, engines) and a
pickle for the Python side (break log, intact bonds, passed mass, reporter schedule), both
written between steps, each replaced atomically. A resumed run opens the HDF5 file again,
drops what was written after the checkpoint, and continues the same series: no gap, no
duplicate. A coupled run checkpoints where an exchange is due (``sim.run`` stops only
there): the solver writes its fields at that time, and a resumed run restarts it from them
(``fluid.case.restart_case``) with the coupling's own state from the pickle.

    built = resume(scene)          # instead of build(scene), with the same scene
    run(built)
"""
import os
import pickle

import numpy as np


STATE_VERSION = 6


def paths(scene, kind="checkpoint"):
    """(YADE scene file, Python state file) of the run's checkpoint, or with ``kind`` =
    "postmortem" of the state a failed run stopped in (kept apart: it never replaces the
    last checkpoint a resume continues from)."""
    base = os.path.splitext(scene.outputs.h5_path)[0]
    return base + f".{kind}.yade.bz2", base + f".{kind}.pkl"


# the engines and handles that keep state between steps, in the order they are restored
STATEFUL = ("bond_reader", "breakage", "debris", "coupling", "kinetic_damping", "static_check",
            "dispatcher")


def _python_state(built):
    from yade import O
    return {"version": STATE_VERSION, "iter": O.iter, "time_s": O.time, "scene": built.scene.to_json(),
            "wall_s": built.clock.wall_s(), "cpu_s": built.clock.cpu_s(),
            "parts": {name: getattr(built, name).state() for name in STATEFUL
                      if getattr(built, name) is not None}}


def stale_reason(state_path, scene_json):
    """Why the checkpoint whose Python state is ``state_path`` cannot resume the scene that
    ``scene_json`` describes (``Scene.to_json``): written by another version of this code or
    for another scene; None when it can."""
    with open(state_path, "rb") as f:
        state = pickle.load(f)
    if state.get("version") != STATE_VERSION:
        return f"checkpoint state version {state.get('version')!r}, this code writes {STATE_VERSION}"
    if state.get("scene") != scene_json:
        return "checkpoint of another scene"
    return None


def set_aside(state_path):
    """Rename a checkpoint's two files (``paths``) to ``*.stale``, so that the run starts again."""
    for path in (state_path, state_path[:-len(".pkl")] + ".yade.bz2"):
        if os.path.exists(path):
            os.replace(path, path + ".stale")


def save_checkpoint(built, kind="checkpoint"):
    """Write both files (temporary names, then rename), and flush the HDF5 file."""
    from yade import O
    scene_path, state_path = paths(built.scene, kind)
    if built.writer is not None:
        built.writer.flush()
    O.save(scene_path + ".tmp.bz2")
    os.replace(scene_path + ".tmp.bz2", scene_path)
    with open(state_path + ".tmp", "wb") as f:
        pickle.dump(_python_state(built), f)
    os.replace(state_path + ".tmp", state_path)


def _truncate_h5(writer, time_s, dt_s):
    """Remove every report and snapshot written after ``time_s``."""
    with writer.open() as f:
        _truncate_open_h5(f, time_s, dt_s)


def _truncate_open_h5(f, time_s, dt_s):
    for group in list(f.get("series", {})):
        g = f["series"][group]
        keep = int(np.count_nonzero(g["time_s"][:, 0] <= time_s + 0.5 * dt_s))
        for name in g:
            g[name].resize(keep, axis=0)
    for snap in list(f.get("snapshots", {})):
        if f["snapshots"][snap]["grain_positions_m"].attrs["time_s"] > time_s + 0.5 * dt_s:
            del f["snapshots"][snap]


def reload(built):
    """Continue from the checkpoint just written exactly as a resumed run does, in place: the
    scene loaded back into ``O`` and every stateful part restored from the saved state.

    YADE saves only the real contacts: a loaded scene's collider re-creates the potential ones
    in another order, and sums of contact forces then round differently (5e-14 m after 2,000
    steps, growing chaotically). A DEM-only run reloads its own checkpoint at once, so that a
    run resumed from it later is the same run to the bit."""
    from yade import O
    scene_path, state_path = paths(built.scene)
    with open(state_path, "rb") as f:
        state = pickle.load(f)
    O.load(scene_path)
    _restore_parts(built, state)


def _restore_parts(built, state):
    for name in STATEFUL:
        part = getattr(built, name)
        if part is not None:
            part.restore(state["parts"][name])


def resume(scene, reporters=None):
    """Rebuild the Python handles for ``scene``, then load its checkpoint into ``O``."""
    from yade import O
    from .build import build
    from .output import H5Writer
    scene_path, state_path = paths(scene)
    why = stale_reason(state_path, scene.to_json())
    if why:
        raise ValueError(f"{state_path}: {why}; not resumed")
    with open(state_path, "rb") as f:
        state = pickle.load(f)
    if scene.fluid is not None and state["parts"].get("coupling") is None:
        raise ValueError(f"{state_path}: written between two exchanges: "
                         "a coupled run resumes only from a checkpoint at an exchange")
    h5_path = scene.outputs.h5_path
    os.replace(h5_path, h5_path + ".resume")          # build() would truncate the file
    built = build(scene, reporters=reporters, settle=False,     # the checkpoint holds the settled net
                  fluid_restart_s=state["time_s"] if scene.fluid is not None else None)
    built.writer.close()
    os.replace(h5_path + ".resume", h5_path)
    O.load(scene_path)
    import __main__
    __main__._debrisflow_built = built
    built.writer = H5Writer.reopen(h5_path, scene.outputs.flush_interval_wall_s)
    built.dispatcher.writer = built.writer
    _truncate_h5(built.writer, state["time_s"], O.dt)
    built.clock.wall_before_resume_s = state["wall_s"]
    built.clock.resumed_at_s = state["time_s"]
    built.clock.cpu_before_resume_s = state["cpu_s"]
    _restore_parts(built, state)
    if built.coupling is not None and abs(built.coupling.client.time_s - O.time) > 1e-9 * max(O.time, 1.0):
        raise ValueError(f"resume: the fluid restarted at t = {built.coupling.client.time_s!r} s, "
                         f"the DEM checkpoint is at t = {O.time!r} s")
    return built
