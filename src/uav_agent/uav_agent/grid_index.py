"""A sorted grid of points in the plane: which points lie in a cell and the cells about it,
without looking at every pair (the initial neighbourhoods, the deconfliction's slot pairs)."""
import numba as nb
import numpy as np


@nb.njit(cache=True)
def cell_index(xs, ys, alive, cell):
    """A sorted grid over (xs, ys) with square cells of `cell` metres, of the alive points:
    (x0, y0, columns, rows, start, order): the points of cell (cx, cy) are
    order[start[k]:start[k + 1]] with k = cx * rows + cy, in ascending index order."""
    x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
    for i in range(xs.shape[0]):
        if alive[i]:
            x0, x1 = min(x0, xs[i]), max(x1, xs[i])
            y0, y1 = min(y0, ys[i]), max(y1, ys[i])
    if x0 > x1:
        x0 = x1 = y0 = y1 = 0.0
    columns = int((x1 - x0) / cell) + 1
    rows = int((y1 - y0) / cell) + 1
    key = np.full(xs.shape[0], columns * rows, dtype=np.int64)    # dead points: past the end
    for i in range(xs.shape[0]):
        if alive[i]:
            key[i] = int((xs[i] - x0) / cell) * rows + int((ys[i] - y0) / cell)
    order = np.argsort(key, kind="mergesort")                      # stable: ascending index
    start = np.zeros(columns * rows + 1, dtype=np.int64)
    for i in range(xs.shape[0]):
        if key[i] < columns * rows:
            start[key[i] + 1] += 1
    for k in range(columns * rows):
        start[k + 1] += start[k]
    return x0, y0, columns, rows, start, order
