"""Group III static load test (sim.cable_test): `yade -n -x yade_scripts/cable_load_test.py`,
or all three cables: `/usr/bin/python3 -m studies.runner run yade_scripts/cable_load_test.table -j 2`.
Columns: any of sim.cable_test.DEFAULTS; `preset` = paper | quick | test."""
from sim import cable_test
from sim.build import build, default_reporters
from sim.params import read_params
from sim.run import run

params = read_params(cable_test.DEFAULTS, cable_test.PRESETS)
scene = cable_test.scene_from_params(params)
built = build(scene, reporters=default_reporters(scene) + [cable_test.CableProfileReporter(1e3)])
print(f"[cable_load_test] cable No. {params['loaded_cable']}, preset {params['preset']}: "
      f"{built.placed.net.node_count} nodes, {len(built.placed.bond_body_ids)} bonds, "
      f"relaxation step {built.dt_s:.3g} (fictitious s; mass-scaled)", flush=True)
wall = run(built, end_time_s=params["max_steps"] * built.dt_s)
print(f"[cable_load_test] static={built.static_reached} after {built.scene.name}: "
      f"wall {wall:.1f} s -> {scene.outputs.h5_path}", flush=True)
