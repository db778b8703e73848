"""Smoothing models (SMOOTHING_MODELS) for the exchange fields on the box mesh.

A member is a factory ``f(mesh, length_m) -> smooth``, ``smooth(field)`` taking a per-cell
field (n,) or (n, k) in solver order and returning the smoothed field of the same shape.

``implicit_diffusion`` is one implicit step of diffusion over the length L (CFDEMcoupling's
``constDiffSmoothing``): (I - L^2 lap_h) phi* = phi, lap_h the 7-point Laplacian of the box with
zero flux through its faces. Its inverse has non-negative entries and rows summing to 1, so
phi* is a weighted mean of phi (bounds kept: eps_f stays in [eps_f_min, 1]) and, with equal
cells, sum phi* = sum phi (the integral kept). On the box it is solved exactly in the cosine
basis that diagonalises lap_h: a DCT-II per axis, a division, the inverse transform. A point
source spreads as exp(-|x|/L) / (2L) along a line: variance 2 L^2.
"""
import functools

import numpy as np

from base.families import SMOOTHING_MODELS
from base.validate import ParameterError


@SMOOTHING_MODELS.register("none")
def no_smoothing(mesh, length_m):
    """phi* = phi."""
    return lambda field: np.asarray(field, float)


@functools.lru_cache(maxsize=8)
def _inverse_symbol(n_cells_xyz, cell_size_m, length_m):
    """1 / (1 + L^2 sum_axes 4 sin^2(pi k / 2n) / dx^2), shaped (nz, ny, nx) like a field."""
    axes = []
    for n, dx in zip(n_cells_xyz, cell_size_m):
        k = np.arange(n)
        axes.append(4.0 * np.sin(np.pi * k / (2 * n)) ** 2 / dx ** 2)
    lam_x, lam_y, lam_z = axes
    lam = lam_z[:, None, None] + lam_y[None, :, None] + lam_x[None, None, :]
    return 1.0 / (1.0 + length_m ** 2 * lam)


@SMOOTHING_MODELS.register("implicit_diffusion")
def implicit_diffusion(mesh, length_m):
    """(I - L^2 lap_h) phi* = phi with zero-flux faces (CFDEMcoupling's constDiffSmoothing)."""
    from scipy.fft import dctn, idctn
    if not (np.isfinite(length_m) and length_m > 0):
        raise ParameterError(f"coupling.smoothing_length_m={length_m!r}: implicit_diffusion needs a "
                             f"length > 0 (a cell is {max(mesh.cell_size_m):g} m)")
    nx, ny, nz = mesh.n_cells_xyz
    inv = _inverse_symbol(tuple(mesh.n_cells_xyz), tuple(mesh.cell_size_m), float(length_m))

    def smooth(field):
        a = np.asarray(field, float)
        cols = a.reshape(nz, ny, nx, -1)          # id = i + nx (j + ny k): C order (k, j, i)
        out = np.empty_like(cols)
        for c in range(cols.shape[-1]):
            out[..., c] = idctn(dctn(cols[..., c], type=2, norm="ortho") * inv, type=2, norm="ortho")
        return out.reshape(a.shape)
    return smooth


def smoother(name, mesh, length_m):
    """The smoothing function of the model ``name`` on ``mesh``."""
    return SMOOTHING_MODELS.get(name)(mesh, length_m)
