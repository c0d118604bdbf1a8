"""The planning grid: square cells, row 0 at the northern edge, map frame ENU metres."""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    rows: int
    cols: int
    cell_size: float            # metres
    origin_x: float = 0.0       # map-frame x of the south-west corner, metres
    origin_y: float = 0.0       # map-frame y of the south-west corner, metres
    crs: str = "local"          # projected CRS of the grid, or "local" for synthetic terrain
    crs_origin_x: float = 0.0   # easting of the map origin in `crs`
    crs_origin_y: float = 0.0   # northing of the map origin in `crs`

    @property
    def width(self) -> float:
        return self.cols * self.cell_size

    @property
    def height(self) -> float:
        return self.rows * self.cell_size

    def cell_of(self, x, y):
        """(row, col) of the cell holding map point (x, y); may lie off the grid."""
        col = np.floor((np.asarray(x, dtype=float) - self.origin_x) / self.cell_size).astype(np.int64)
        row = self.rows - 1 - np.floor(
            (np.asarray(y, dtype=float) - self.origin_y) / self.cell_size).astype(np.int64)
        return row, col

    def centre_of(self, row, col):
        """Map-frame (x, y) of a cell centre."""
        x = self.origin_x + (np.asarray(col, dtype=float) + 0.5) * self.cell_size
        y = self.origin_y + (self.rows - np.asarray(row, dtype=float) - 0.5) * self.cell_size
        return x, y

    def contains(self, x, y):
        """True where map point (x, y) lies on the grid (boundary included at the low side)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        return ((x >= self.origin_x) & (x < self.origin_x + self.width)
                & (y >= self.origin_y) & (y < self.origin_y + self.height))

    def as_dict(self) -> dict:
        return dict(rows=self.rows, cols=self.cols, cell_size=self.cell_size,
                    origin_x=self.origin_x, origin_y=self.origin_y, crs=self.crs,
                    crs_origin_x=self.crs_origin_x, crs_origin_y=self.crs_origin_y)
