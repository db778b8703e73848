"""Debris flow, dry or a mixture, hitting a barrier (sim.debris_impact):
`/usr/bin/python3 yade_scripts/debris_impact.py` (no port; `yade -n -x` works too), or Group I (four slopes):
`/usr/bin/python3 -m studies.runner run yade_scripts/debris_impact.table -j 2`.
Columns: any of sim.debris_impact.DEFAULTS; `preset` = paper | quick | study | reference | test.
`checkpoint_interval_s` > 0 saves the run that often; `resume` = True continues a stopped run
from its checkpoint (SIGTERM writes one too)."""
import os

from sim import debris_impact
from sim.build import build
from sim.checkpoint import paths, resume
from sim.params import read_params
from sim.run import run

params = read_params(debris_impact.DEFAULTS, debris_impact.PRESETS)
scene = debris_impact.scene_from_params(params)
if params["resume"] and os.path.isfile(paths(scene)[1]):
    built = resume(scene)
    print(f"[debris_impact] resumed from {paths(scene)[0]} at t = {built.clock.resumed_at_s:.6g} s", flush=True)
else:
    built = build(scene)
case = f"{params['preset']} {params['fluid']}"
print(f"[debris_impact] preset {params['preset']}: {debris_impact.describe(built, case=case)}", flush=True)
wall = run(built)
print(f"[debris_impact] done: wall {wall:.1f} s -> {scene.outputs.h5_path}", flush=True)
