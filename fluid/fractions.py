"""Where the water starts: exact volume fractions of a box's cells inside a box or below a
plane, and the cells' centres in blockMesh's order (x fastest)."""
import numpy as np

from base.validate import ParameterError


def cell_centres(size, n):
    """Centres (n, 3) of the box's cells in blockMesh's order (x fastest)."""
    d = [L / k for L, k in zip(size, n)]
    xs = (np.arange(n[0]) + 0.5) * d[0]
    ys = (np.arange(n[1]) + 0.5) * d[1]
    zs = (np.arange(n[2]) + 0.5) * d[2]
    Z, Y, X = np.meshgrid(zs, ys, xs, indexing="ij")     # x fastest
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])


def box_fraction(size, n, box):
    """Exact volume fraction of each cell inside the axis-aligned box ((x0,x1),(y0,y1),(z0,z1))."""
    fr = []
    for axis in range(3):
        d = size[axis] / n[axis]
        lo = np.arange(n[axis]) * d
        a, b = box[axis]
        fr.append(np.clip((np.minimum(lo + d, b) - np.maximum(lo, a)) / d, 0.0, 1.0))
    F = fr[2][:, None, None] * fr[1][None, :, None] * fr[0][None, None, :]
    return F.ravel()


def _clip_area(poly, nrm, c):
    """Area of polygon poly (list of (x, y)) where nrm . p <= c (Sutherland-Hodgman, one edge)."""
    out = []
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        fp, fq = nrm[0] * p[0] + nrm[1] * p[1] - c, nrm[0] * q[0] + nrm[1] * q[1] - c
        if fp <= 0:
            out.append(p)
        if fp * fq < 0:
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    if len(out) < 3:
        return 0.0
    x = np.array([o[0] for o in out])
    y = np.array([o[1] for o in out])
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def plane_fraction(size, n, point, normal):
    """Exact volume fraction of each cell on the side (r - point) . normal <= 0.

    The normal must lie in the x-y plane (the channel's tilt plane); cells are prisms in z."""
    nx_, ny_, nz_ = normal
    if abs(nz_) > 1e-12:
        raise ParameterError(f"water plane normal={normal!r}: must have a zero z component")
    c = nx_ * point[0] + ny_ * point[1]
    dx, dy = size[0] / n[0], size[1] / n[1]
    fr2 = np.empty((n[1], n[0]))
    for j in range(n[1]):
        for i in range(n[0]):
            x0, y0 = i * dx, j * dy
            poly = [(x0, y0), (x0 + dx, y0), (x0 + dx, y0 + dy), (x0, y0 + dy)]
            fr2[j, i] = _clip_area(poly, (nx_, ny_), c) / (dx * dy)
    return np.tile(fr2.ravel(), n[2])
