"""Watch a study row's barrier nodes from its last checkpoint: every few steps the fastest node's
speed and the fastest spin, until a time or a runaway (a node faster than ``--runaway-m-s``),
then the runaway node's bonds and contacts. For a run that blew up in the net: which node went
first, where, and how fast the nodes moved before it.

    /usr/bin/python3 -m studies.net_watch TABLE --line L --until-s T [--out DIR] [--study NAME]
        [--script yade_scripts/X.py] [--every-steps N] [--step-scale F] [--runaway-m-s V]

The row's results folder is copied to a temporary one, so that its checkpoint and HDF5 file
stay as they were. ``--step-scale`` multiplies the resumed step (the same state watched at
another step; the exchange stays every so many steps)."""
import argparse
import importlib
import os
import shutil
import tempfile

import numpy as np

from . import runs as R
from .runner import SCRIPTS, plan


def fastest(values, ids):
    """(largest value, its id)."""
    k = int(np.argmax(values))
    return float(values[k]), int(ids[k])


def watch(scene, until_s, every_steps, step_scale, runaway_m_s):
    """Resume ``scene`` (its checkpoint in the current folder) and step it, printing a line
    every ``every_steps``; (the run's handles, the runaway node's id or None)."""
    from yade import O
    from sim.checkpoint import resume
    built = resume(scene)
    O.labeledEngine("progress").dead = True
    O.dt *= step_scale
    nodes = np.asarray(built.placed.body_ids)
    while O.time < until_s:
        O.run(every_steps, True)
        states = [O.bodies[int(i)].state for i in nodes]
        speed, node = fastest(np.array([s.vel.norm() for s in states]), nodes)
        spin, spinning = fastest(np.array([s.angVel.norm() for s in states]), nodes)
        print("step %d t %.5f s: fastest node %.3g m/s (%d), fastest spin %.3g rad/s (%d)"
              % (O.iter, O.time, speed, node, spin, spinning), flush=True)
        if speed > runaway_m_s:
            return built, node
    return built, None


def describe_node(node_id):
    """The node's position, mass, inertia, speed and spin, and each interaction's stiffnesses,
    forces and overlap (YADE's names)."""
    from yade import O
    b = O.bodies[node_id]
    lines = [f"node {node_id}: position {tuple(round(x, 4) for x in b.state.pos)} m, mass {b.state.mass:.4g} kg, "
             f"inertia {b.state.inertia[0]:.4g} kg m^2, speed {b.state.vel.norm():.4g} m/s, "
             f"spin {b.state.angVel.norm():.4g} rad/s, rotation a step {b.state.angVel.norm() * O.dt:.3g} rad"]
    for inter in b.intrs():
        other = O.bodies[inter.id2 if inter.id1 == node_id else inter.id1]
        phys = inter.phys
        parts = [f"{k} {getattr(phys, k):.4g}" for k in ("kn", "ks", "kr", "ktw") if hasattr(phys, k)]
        parts += [f"|{k}| {getattr(phys, k).norm():.4g} N" for k in ("normalForce", "shearForce") if hasattr(phys, k)]
        if hasattr(inter.geom, "penetrationDepth"):
            parts.append(f"overlap {inter.geom.penetrationDepth:.4g} m")
        lines.append(f"  with body {other.id} (radius {getattr(other.shape, 'radius', 0):.4g} m, "
                     f"mass {other.state.mass:.4g} kg), {type(phys).__name__}: {', '.join(parts)}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("table")
    ap.add_argument("--line", type=int, required=True)
    ap.add_argument("--out", help="the row's results folder (default: the runner's)")
    ap.add_argument("--study", help="the study the table belongs to (default: its folder's)")
    ap.add_argument("--script", help="the scene script (default: the study's, or the table's namesake)")
    ap.add_argument("--until-s", type=float, required=True, help="simulated time to watch to")
    ap.add_argument("--every-steps", type=int, default=11)
    ap.add_argument("--step-scale", type=float, default=1.0)
    ap.add_argument("--runaway-m-s", type=float, default=30.0)
    a = ap.parse_args(argv)
    planned = plan(a.table, out_dir=a.out, study=a.study, script=a.script, lines=[a.line])
    row, = planned.rows
    if not os.path.exists(row.checkpoint):
        raise SystemExit(f"{row.checkpoint}: no checkpoint to resume")
    mod = importlib.import_module(SCRIPTS[os.path.relpath(planned.script, R.REPO)])
    scene = mod.scene_from_params(R.resolve(R.read_table(a.table)[a.line], mod.DEFAULTS, mod.PRESETS))
    work = os.path.join(tempfile.mkdtemp(prefix="net_watch_"), "results")
    shutil.copytree(row.out_dir, work, ignore=shutil.ignore_patterns(".runner", "*.log"))
    os.chdir(work)
    built, runaway = watch(scene, a.until_s, a.every_steps, a.step_scale, a.runaway_m_s)
    if runaway is not None:
        print(describe_node(runaway))
    if built.coupling is not None:
        built.coupling.client.kill()
    shutil.rmtree(os.path.dirname(work))


if __name__ == "__main__":
    main()
