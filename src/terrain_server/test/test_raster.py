import numpy as np

from terrain_server.grid import Grid
from terrain_server.raster import segment_cells

GRID = Grid(rows=10, cols=10, cell_size=100.0)


def test_diagonal_segment_crosses_every_cell_with_lengths_summing_to_its_length():
    rows, cols, lengths = segment_cells(GRID, 50.0, 50.0, 950.0, 450.0)
    assert abs(lengths.sum() - np.hypot(900.0, 400.0)) < 1e-9
    # consecutive cells are 4-neighbours: no cell is skipped
    steps = np.abs(np.diff(rows)) + np.abs(np.diff(cols))
    assert np.all(steps == 1)
    assert (rows[0], cols[0]) == (9, 0) and (rows[-1], cols[-1]) == (5, 9)


def test_axis_aligned_segment_and_off_grid_parts():
    rows, cols, lengths = segment_cells(GRID, -250.0, 150.0, 350.0, 150.0)
    assert list(cols) == [0, 1, 2, 3] and set(rows) == {8}
    assert abs(lengths.sum() - 350.0) < 1e-9


def test_a_diagonal_through_cell_corners_does_not_count_the_cells_it_only_touches():
    rows, cols, lengths = segment_cells(GRID, 50.0, 50.0, 350.0, 350.0)
    assert list(cols) == [0, 1, 2, 3] and list(rows) == [9, 8, 7, 6]
    assert np.all(lengths > 0)


def test_a_zero_length_segment_is_its_own_cell():
    rows, cols, lengths = segment_cells(GRID, 150.0, 150.0, 150.0, 150.0)
    assert list(rows) == [8] and list(cols) == [1] and lengths[0] == 0.0
