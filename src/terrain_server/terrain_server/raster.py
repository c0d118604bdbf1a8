"""Segment rasterisation: every cell a segment crosses, with the length inside each
(the thesis' getNextBlock, as an exact grid traversal after Amanatides and Woo)."""
import numpy as np
from numba import njit


@njit(cache=True)
def traverse(x0, y0, x1, y1, origin_x, origin_y, cell_size, rows, cols, out_rows, out_cols, out_len):
    """Cells crossed by the map segment (x0, y0) -> (x1, y1), in order, with the length of
    the segment inside each. Writes into the out_* buffers; returns the number of cells.
    Cells off the grid are skipped, and so are cells the segment only touches at a corner
    (zero length inside). The buffers need rows + cols + 2 entries."""
    gx0 = (x0 - origin_x) / cell_size
    gy0 = (y0 - origin_y) / cell_size
    gx1 = (x1 - origin_x) / cell_size
    gy1 = (y1 - origin_y) / cell_size
    dx = gx1 - gx0
    dy = gy1 - gy0
    length = np.hypot(x1 - x0, y1 - y0)
    cx = int(np.floor(gx0))
    cy = int(np.floor(gy0))
    ex = int(np.floor(gx1))
    ey = int(np.floor(gy1))
    step_x = 1 if dx > 0 else -1
    step_y = 1 if dy > 0 else -1
    inf = np.inf
    t_max_x = ((cx + (1 if dx > 0 else 0)) - gx0) / dx if dx != 0 else inf
    t_max_y = ((cy + (1 if dy > 0 else 0)) - gy0) / dy if dy != 0 else inf
    t_dx = abs(1.0 / dx) if dx != 0 else inf
    t_dy = abs(1.0 / dy) if dy != 0 else inf
    n = 0
    t = 0.0
    limit = abs(ex - cx) + abs(ey - cy) + 1
    for _ in range(limit):
        t_next = min(t_max_x, t_max_y, 1.0)
        inside = t_next - t > 1e-12 or (length == 0.0 and n == 0)
        if inside and 0 <= cx < cols and 0 <= cy < rows and n < out_rows.shape[0]:
            out_rows[n] = rows - 1 - cy
            out_cols[n] = cx
            out_len[n] = (t_next - t) * length
            n += 1
        if t_next >= 1.0:
            break
        t = t_next
        if t_max_x < t_max_y:
            cx += step_x
            t_max_x += t_dx
        else:
            cy += step_y
            t_max_y += t_dy
    return n


def segment_cells(grid, x0, y0, x1, y1):
    """Python helper: (rows, cols, lengths) arrays of the cells the segment crosses."""
    size = grid.rows + grid.cols + 2
    r = np.empty(size, np.int64)
    c = np.empty(size, np.int64)
    ln = np.empty(size, np.float64)
    n = traverse(float(x0), float(y0), float(x1), float(y1), grid.origin_x, grid.origin_y,
                 grid.cell_size, grid.rows, grid.cols, r, c, ln)
    return r[:n], c[:n], ln[:n]
