"""What bounds the time step at the paper's scale: each pair's stable-step bound and the net's.

    /usr/bin/python3 -m bench.step_bounds        -> bench/step_bounds_results.json

For the `paper` preset (Table 1, the paper's moduli) and `design` (the same geometry, grain
and wall moduli x 0.1), the scene is built (the net unsettled: the bounds do not depend on
its sag) and the bounds of ``sim.build`` are evaluated one by one: grain-grain, grain-wall
and grain-node Hertz contacts (the faster of the normal and the tangential mode with
rotation, the smallest grain at ``max_impact_speed_m_s``), the node's side of a grain
contact, and the net's bonds (``sim.timestep``). The step is ``dt_safety`` times the least."""
import json
import pathlib
import tempfile


def bounds(preset):
    from sim import debris_impact
    from sim.build import barrier_dt_limit, build
    from sim.contacts import pair_dt
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset, "fluid": "dry",
         "out_dir": tempfile.mkdtemp(prefix="step_bounds_")}
    scene = debris_impact.scene_from_params(p)
    built = build(scene, settle=False)
    d, node = scene.debris, scene.barrier.node
    r, v = float(built.debris_radii_m.min()), d.max_impact_speed_m_s
    limits = {"grain_grain_s": pair_dt(r, d.material, r, d.material, v),
              "grain_wall_s": pair_dt(r, d.material, None, scene.walls.material, v),
              "grain_node_s": pair_dt(r, d.material, node.radius_m, node, v),
              "node_grain_s": pair_dt(node.radius_m, node, r, d.material, v),
              "net_bonds_s": barrier_dt_limit(built.placed)}
    built.writer.close()
    return {"dt_s": built.dt_s, "dt_safety": scene.run.dt_safety, "limits": limits,
            "bound_by": min(limits, key=limits.get),
            "grains": len(built.debris.ids), "nodes": len(built.placed.body_ids)}


def main():
    out = {preset: bounds(preset) for preset in ("paper", "design")}
    path = pathlib.Path(__file__).with_name("step_bounds_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
