"""Cell-linked-list neighbour search (numba), producing CSR-style neighbour arrays.

A list is built with a search radius ``2h + skin``. The skin keeps it valid while particles
move: every operator of a step shares it, and the solver keeps it over the next steps until some
particle has moved half the skin since the build (:meth:`NeighbourList.valid_for`). Kernel
values vanish beyond 2h, so the extra pairs only cost a little arithmetic.
"""
import numba as nb
import numpy as np


@nb.njit(cache=True)
def _max_displacement2(x, y, x0, y0):
    """max_i |r_i - r0_i|^2, in one pass (numpy's four temporaries took 75 us twice a step)."""
    m = 0.0
    for i in range(x.size):
        dx = x[i] - x0[i]
        dy = y[i] - y0[i]
        m = max(m, dx * dx + dy * dy)
    return m


@nb.njit(cache=True)
def _bin(x, y, radius):
    n = x.size
    xmin = x.min()
    ymin = y.min()
    nx = int((x.max() - xmin) / radius) + 1
    ny = int((y.max() - ymin) / radius) + 1
    cell = np.empty(n, np.int64)
    for i in range(n):
        cx = int((x[i] - xmin) / radius)
        cy = int((y[i] - ymin) / radius)
        cell[i] = cy * nx + cx
    count = np.zeros(nx * ny + 1, np.int64)
    for i in range(n):
        count[cell[i] + 1] += 1
    for c in range(nx * ny):
        count[c + 1] += count[c]
    order = np.empty(n, np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return cell, count, order, nx, ny


@nb.njit(cache=True, parallel=True)
def _search(x, y, radius, cell, cstart, order, nx, ny):
    n = x.size
    r2 = radius * radius
    # positions in cell order: the candidate loops read contiguous memory
    xs = x[order]
    ys = y[order]
    # one distance pass: each particle writes into room for all its candidates (the 3 x 3
    # cells around it), then the lists are packed; a counting pass first cost a second sweep
    room = np.zeros(n + 1, np.int64)
    for i in nb.prange(n):
        cx = cell[i] % nx
        cy = cell[i] // nx
        x0 = max(cx - 1, 0)
        x1 = min(cx + 2, nx)
        c = 0
        for oy in range(max(cy - 1, 0), min(cy + 2, ny)):
            c += cstart[oy * nx + x1] - cstart[oy * nx + x0]
        room[i + 1] = c
    room = np.cumsum(room)
    tmp = np.empty(room[n], np.uint32)
    counts = np.zeros(n + 1, np.int64)
    for i in nb.prange(n):
        cx = cell[i] % nx
        cy = cell[i] // nx
        x0 = max(cx - 1, 0)
        x1 = min(cx + 2, nx)
        xi = x[i]
        yi = y[i]
        p = room[i]
        for oy in range(max(cy - 1, 0), min(cy + 2, ny)):
            # the cells of one row of the stencil are contiguous in cell order
            for k in range(cstart[oy * nx + x0], cstart[oy * nx + x1]):
                dx = xi - xs[k]
                dy = yi - ys[k]
                # written always, kept by advancing p: a third of the candidates pass, a
                # branch on it mispredicted often (the room holds every candidate)
                tmp[p] = order[k]
                p += (dx * dx + dy * dy < r2) & (order[k] != i)
        counts[i + 1] = p - room[i]
    start = np.cumsum(counts).astype(np.uint32)
    nbr = np.empty(start[n], np.uint32)
    for i in nb.prange(n):
        q = room[i]
        for k in range(start[i], start[i + 1]):
            nbr[k] = tmp[q]
            q += 1
    return start, nbr


class NeighbourList:
    """CSR neighbour list: neighbours of particle i are ``nbr[start[i]:start[i+1]]`` (self excluded)."""

    __slots__ = ("start", "nbr", "radius", "x_ref", "y_ref")

    def __init__(self, x, y, radius):
        cell, cstart, order, nx, ny = _bin(x, y, radius)
        self.start, self.nbr = _search(x, y, radius, cell, cstart, order, nx, ny)
        self.radius = radius
        self.x_ref = x.copy()
        self.y_ref = y.copy()

    def valid_for(self, x, y, support):
        """True if the list still holds every pair closer than ``support`` at positions x, y."""
        d = np.sqrt(_max_displacement2(x, y, self.x_ref, self.y_ref))
        return 2.0 * d <= self.radius - support
