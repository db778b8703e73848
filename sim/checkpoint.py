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
import time

import numpy as np

from .clock import cpu_s

STATE_VERSION = 3


def paths(scene, kind="checkpoint"):
    """(YADE scene file, Python state file) of the run's checkpoint, or with ``kind`` =
    "postmortem" of the state a failed run stopped in (kept apart: it never replaces the
    last checkpoint a resume continues from)."""
    base = os.path.splitext(scene.outputs.h5_path)[0]
    return base + f".{kind}.yade.bz2", base + f".{kind}.pkl"


def _python_state(built):
    from yade import O
    state = {"version": STATE_VERSION, "iter": O.iter, "time_s": O.time, "scene": built.scene.to_json(),
             "wall_s": built.wall_before_resume_s + (time.time() - built.started_wall),
             "cpu_s": built.cpu_before_resume_s + (cpu_s() - built.started_cpu_s)}
    if built.bond_reader is not None:
        state["intact"] = built.bond_reader.intact.copy()
        state["bonds_gone"] = list(built.bond_reader.gone)     # broken natively, not yet logged
    if built.breakage is not None:
        b = built.breakage
        state["breakage"] = {"rows": list(b.log.rows), "checks": b.checks, "bond_reads": b.bond_reads,
                             "last_iter": b._last_iter, "last_u": b._last_u,
                             "last_sigma": b._last_sigma, "last_tau": b._last_tau}
    if built.debris is not None:
        d = built.debris
        state["debris"] = {"alive": d.alive.copy(), "passed_mass_kg": d.passed_mass_kg,
                           "passed_count": dict(d.passed_count)}
    if built.coupling is not None:   # only at an exchange are the solver's fields saved with it
        at_exchange = O.iter % built.coupling_interval_steps == 0
        state["coupling"] = built.coupling.checkpoint_state() if at_exchange else None
    if built.kinetic_damping is not None:   # a stop spans two steps; the peak search, one
        k = built.kinetic_damping
        state["kinetic_damping"] = {"last_J": k.last_J, "stopping": k.stopping, "resets": k.resets}
    if built.static_check is not None:      # rest is two checks in a row
        state["static_below"] = built.static_check.below
    if built.dispatcher is not None:
        state["next_due_s"] = list(built.dispatcher.next_due_s)
        state["snapshot_counts"] = [getattr(r, "count", None) for r in built.dispatcher.reporters]
    return state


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
    """Continue from the checkpoint just written exactly as a resumed run does, in place.

    YADE saves only the real contacts: a loaded scene's collider re-creates the potential ones
    in another order, and sums of contact forces then round differently (5e-14 m after 2,000
    steps, growing chaotically). A DEM-only run reloads its own checkpoint at once, so that a
    run resumed from it later is the same run to the bit."""
    import __main__
    keep = {k: getattr(built, k) for k in ("wall_before_resume_s", "cpu_before_resume_s",
                                           "started_wall", "started_cpu_s", "resumed_at_s")}
    fresh = resume(built.scene, reporters=built.dispatcher.reporters if built.dispatcher is not None else None)
    built.__dict__.update(fresh.__dict__)
    built.__dict__.update(keep)
    for part in list(built.__dict__.values()):     # engines' handles (static check, dispatcher)
        if getattr(part, "built", None) is fresh:
            part.built = built
    progress = getattr(__main__, "_debrisflow_progress", None)
    if progress is not None:
        progress.static_check = built.static_check
    __main__._debrisflow_built = built


def resume(scene, reporters=None):
    """Rebuild the Python handles for ``scene``, then load its checkpoint into ``O``."""
    from yade import O
    from .build import build
    from .bulk import BodyTable
    from .output import H5Writer
    scene_path, state_path = paths(scene)
    with open(state_path, "rb") as f:
        state = pickle.load(f)
    if state["version"] != STATE_VERSION or state["scene"] != scene.to_json():
        raise ValueError(f"{state_path}: checkpoint of another scene or version; not resumed")
    if scene.fluid is not None and state.get("coupling") is None:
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
    built.wall_before_resume_s = state["wall_s"]
    built.resumed_at_s = state["time_s"]
    built.cpu_before_resume_s = state.get("cpu_s", 0.0)
    if built.bond_reader is not None:
        reader = built.bond_reader
        reader.intact = state["intact"]
        reader.gone = list(state["bonds_gone"])
        reader.interactions = [O.interactions[int(a), int(b)] if ok else None
                               for (a, b), ok in zip(built.placed.bond_body_ids, reader.intact)]
    if built.breakage is not None:
        b, s = built.breakage, state["breakage"]
        b.log.rows = s["rows"]
        b.checks, b.bond_reads = s["checks"], s["bond_reads"]
        b._last_iter, b._last_u, b._last_sigma, b._last_tau = (s["last_iter"], s["last_u"],
                                                               s["last_sigma"], s["last_tau"])
    if built.coupling is not None:
        built.coupling.restore(state["coupling"])
        if abs(built.coupling.client.time_s - O.time) > 1e-9 * max(O.time, 1.0):
            raise ValueError(f"resume: the fluid restarted at t = {built.coupling.client.time_s!r} s, "
                             f"the DEM checkpoint is at t = {O.time!r} s")
    if built.debris is not None:
        d, s = built.debris, state["debris"]
        d.alive, d.passed_mass_kg, d.passed_count = s["alive"], s["passed_mass_kg"], s["passed_count"]
        d.table = BodyTable()   # the loaded scene's bodies
    if built.kinetic_damping is not None:
        k, s = built.kinetic_damping, state["kinetic_damping"]
        k.last_J, k.stopping, k.resets = s["last_J"], s["stopping"], s["resets"]
    if built.static_check is not None:
        built.static_check.below = state["static_below"]
    if built.dispatcher is not None:
        built.dispatcher.next_due_s = state["next_due_s"]
        for r, count in zip(built.dispatcher.reporters, state["snapshot_counts"]):
            if count is not None:
                r.count = count
    return built
