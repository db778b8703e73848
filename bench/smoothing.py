"""What each smoothing model (coupling/smoothing.py) costs per exchange: ``compute_exchange``
on the paper's mesh (9 x 2 x 1.2 m in 0.15 m cells: 6,240 cells) with its 6,748 grains packed
at phi 0.4983 in the block (random centres: the cost does not depend on the packing), divided
porosity, for each smoothing model; the smoothing's own time alone as well; and the share of a
seepage block's resistance that the smoothing keeps (``seepage_resistance_ratios``).

    /usr/bin/python3 -m bench.smoothing     -> bench/smoothing_results.json
"""
import json
import pathlib
import time

import numpy as np

from coupling import BoxMesh, compute_exchange
from coupling.exchange import smoothed_coefficients
from coupling.smoothing import smoother

REPEATS = 20
LENGTH_M = 0.15          # one cell
MESH = BoxMesh((9.0, 2.0, 1.2), (60, 13, 8))
GRAINS = 6748
BLOCK_M = (1.2, 1.05, 1.2)   # Table 1's block, at the upstream end


def _interleaved_median_s(fns):
    """{name: median s} of the callables run in turn, REPEATS rounds (after one warm-up each)."""
    times = {k: [] for k in fns}
    for fn in fns.values():
        fn()
    for _ in range(REPEATS):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) for k, v in times.items()}


def seepage_resistance_ratios():
    """What smoothing does to a porous block's resistance to seepage: the block of
    tests/test_fluid_seepage.py (eps_f 0.5 over 32 of a 1 m column's 80 cells, Ksl uniform)
    smoothed over 1, 2 and 4 cells; in plug flow q = eps_f U the drop is q sum(Ksl / eps_f) dy,
    so the ratio of that sum after and before is the resistance kept: by the exchange's
    smoothing (``smoothed_coefficients``) and by spreading Ksl V itself, as constDiffSmoothing does."""
    ny = 80
    mesh = BoxMesh((1.0 / ny, 1.0, 1.0 / ny), (1, ny, 1))
    y = (np.arange(ny) + 0.5) / ny
    block = (y > 0.3) & (y < 0.7)
    eps, ksl = np.where(block, 0.5, 1.0), np.where(block, 4.905e5, 0.0)
    out = {"exchange": {}, "ksl_spread": {}}
    for cells in (1, 2, 4):
        smooth = smoother("implicit_diffusion", mesh, cells / ny)
        eps_s = 1.0 - smooth(1.0 - eps)
        kept = smoothed_coefficients(smooth, eps, eps_s, ksl, np.zeros((ny, 3)))[0]
        out["exchange"][str(cells)] = float(np.sum(kept / eps_s) / np.sum(ksl / eps))
        out["ksl_spread"][str(cells)] = float(np.sum(smooth(ksl) / eps_s) / np.sum(ksl / eps))
    return out


def paper_exchange_inputs(rng):
    """(positions, velocities, radii, fluid U, alpha) of the paper's grains at random centres
    in the block and a random fluid velocity on MESH: what one exchange takes."""
    radii = np.where(rng.uniform(size=GRAINS) < 0.5, 0.02, 0.04)
    pos = rng.uniform(0.05, 1.0, (GRAINS, 3)) * np.array(BLOCK_M)
    vel = rng.normal(size=(GRAINS, 3))
    u = rng.normal(size=(MESH.n_cells, 3))
    return pos, vel, radii, u, np.ones(MESH.n_cells)


def main():
    rng = np.random.default_rng(0)
    pos, vel, radii, u, alpha = paper_exchange_inputs(rng)
    field, vec = rng.uniform(size=MESH.n_cells), rng.normal(size=(MESH.n_cells, 3))
    models = {"none": 0.0, "implicit_diffusion": LENGTH_M}
    exchange = _interleaved_median_s({
        name: (lambda name=name, length=length: compute_exchange(
            MESH, pos, vel, radii, u, alpha, gravity_m_s2=(5.6, -8.0, 0.0), smoothing=name,
            smoothing_length_m=length)) for name, length in models.items()})
    fields = _interleaved_median_s({   # eps_f, Ksl V / eps_f, Ksl V Us, eps_f U: what one exchange smooths
        name: (lambda s=smoother(name, MESH, length): (s(field), s(field), s(vec), s(vec))) for name, length in models.items()})
    out = {"mesh_cells": MESH.n_cells, "grains": GRAINS, "length_m": LENGTH_M, "repeats": REPEATS,
           "models": {name: {"exchange_ms": 1e3 * exchange[name], "smoothing_ms_per_exchange": 1e3 * fields[name]}
                      for name in models},
           "seepage_resistance_kept_by_length_cells": seepage_resistance_ratios()}
    path = pathlib.Path(__file__).with_name("smoothing_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
