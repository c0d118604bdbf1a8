"""Run GDAL's viewshed for a list of observers; executed by Debian's python3 (python3-gdal).

argv: geotiff, observers.json, output.npz. observers.json holds the observer cells and the
shared settings; the output holds, per observer, the visibility raster (1 visible, 0 not,
2 out of range), its row/column offset in the grid, and the time of each call."""
import json
import sys
import time

import numpy as np
from osgeo import gdal

VISIBLE, INVISIBLE, OUT_OF_RANGE = 1, 0, 2


def main(tif, spec_path, out_path):
    spec = json.load(open(spec_path))
    ds = gdal.Open(tif)
    band = ds.GetRasterBand(1)
    gt = ds.GetGeoTransform()
    results, times, offsets = {}, [], []

    def run(r, c):
        # a quarter cell inside the cell, so that GDAL's rounding or truncation both pick it
        x = gt[0] + (c + 0.25) * gt[1]
        y = gt[3] + (r + 0.25) * gt[5]
        t0 = time.perf_counter()
        out = gdal.ViewshedGenerate(band, "MEM", "viewshed", [], x, y, spec["antenna"], spec["target"],
                                    VISIBLE, INVISIBLE, OUT_OF_RANGE, -1.0, spec["curvature"],
                                    gdal.GVM_Edge, spec["max_dist"])
        elapsed = time.perf_counter() - t0
        return out, elapsed

    run(*spec["observers"][0])  # warm-up (driver registration, first allocation)
    for i, (r, c) in enumerate(spec["observers"]):
        out, elapsed = run(r, c)
        ogt = out.GetGeoTransform()
        results[f"v{i}"] = out.GetRasterBand(1).ReadAsArray()
        offsets.append((round((ogt[3] - gt[3]) / gt[5]), round((ogt[0] - gt[0]) / gt[1])))
        times.append(elapsed)
    np.savez(out_path, times=np.array(times), offsets=np.array(offsets), version=gdal.__version__, **results)


if __name__ == "__main__":
    main(*sys.argv[1:4])
