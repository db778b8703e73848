"""What each porosity method (coupling/porosity.py) costs per exchange: ``compute_exchange``
on the paper's mesh (9 x 2 x 1.2 m in 0.15 m cells: 6,240 cells) with its 6,748 grains at
random centres in the block, for ``divided`` (512 sample points) and ``caps``; the weights'
own time as well. Interleaved repeats, medians.

    /usr/bin/python3 -m bench.porosity     -> bench/porosity_results.json
"""
import json
import os
import pathlib

import numpy as np

from bench.smoothing import GRAINS, MESH, REPEATS, _interleaved_median_s, paper_exchange_inputs
from coupling import compute_exchange
from coupling.porosity import cap_weights, divided_weights

METHODS = {"divided": divided_weights, "caps": cap_weights}


def main():
    pos, vel, radii, u, alpha = paper_exchange_inputs(np.random.default_rng(0))
    exchange = _interleaved_median_s({
        name: (lambda name=name: compute_exchange(MESH, pos, vel, radii, u, alpha,
                                                  gravity_m_s2=(5.6, -8.0, 0.0), porosity=name))
        for name in METHODS})
    weights = _interleaved_median_s({name: (lambda fn=fn: fn(MESH, pos, radii)) for name, fn in METHODS.items()})
    out = {"mesh_cells": MESH.n_cells, "grains": GRAINS, "repeats": REPEATS,
           "load_average_1_5_15": os.getloadavg(),
           "methods": {name: {"exchange_ms": 1e3 * exchange[name], "weights_ms": 1e3 * weights[name]}
                       for name in METHODS}}
    path = pathlib.Path(__file__).with_name("porosity_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
