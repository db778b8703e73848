"""The quiet bed (sim.quiet_bed) with every porosity method, and with the fields smoothed over a
cell: the largest pore-pressure deviation over the wet cells (/ rho g h), alpha's excursion
beyond [0, 1], the water's drift and the net fluid force against Archimedes', over every
exchange of 1.2 s, and the wall time. tests/test_quiet_bed.py asserts the default's and the
smoothed one's; here the rest, for the README.

    /usr/bin/python3 -m bench.quiet_bed     -> bench/quiet_bed_results.json
"""
import json
import pathlib
import tempfile
import time

from base.scene import Coupling

VARIANTS = {"caps": Coupling(porosity="caps"),
            "caps_smoothed_0.15m": Coupling(porosity="caps", smoothing="implicit_diffusion", smoothing_length_m=0.15),
            "divided": Coupling(porosity="divided"),
            "divided_smoothed_0.15m": Coupling(porosity="divided", smoothing="implicit_diffusion",
                                               smoothing_length_m=0.15),
            "centre": Coupling(porosity="centre")}


def main():
    from sim import quiet_bed
    bed = quiet_bed.settled_bed()
    out = {"date": time.strftime("%Y-%m-%d"), "wet_s": quiet_bed.WET_S, "variants": {}}
    for name, coupling in VARIANTS.items():
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            worst = quiet_bed.run(quiet_bed.wet_scene(bed, pathlib.Path(tmp) / "bed.h5", coupling))
            worst["wall_s"] = time.perf_counter() - t0
        out["variants"][name] = worst
        print(name, worst, flush=True)
    path = pathlib.Path(__file__).with_name("quiet_bed_results.json")
    path.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
