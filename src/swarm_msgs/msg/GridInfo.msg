# Geometry of the planning grid. Cell (row, col) has its centre at
# x = origin_x + (col + 0.5) * cell_size, y = origin_y + (rows - row - 0.5) * cell_size
# (row 0 is the northern edge, as in a raster). The map frame is ENU metres (REP 103).
float64 origin_x                    # map-frame x of the south-west grid corner, metres
float64 origin_y                    # map-frame y of the south-west grid corner, metres
float64 cell_size                   # metres, square cells
uint32 rows                         # number of rows (north-south)
uint32 cols                         # number of columns (east-west)
string crs                          # projected CRS of the grid ("EPSG:32611" ...); "local" for synthetic terrain
float64 crs_origin_x                # easting of the map origin in that CRS, metres (0 if local)
float64 crs_origin_y                # northing of the map origin in that CRS, metres (0 if local)
