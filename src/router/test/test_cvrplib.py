"""CVRPLIB files (router/cvrplib.py): per-edge rounding, bad files named."""
import numpy as np
import pytest

from router.cvrplib import InstanceError, read_vrp, rounded_distances


def test_rounding_is_per_edge():
    D = rounded_distances(np.array([[0.0, 0.0], [0.0, 1.5], [3.0, 4.0]]))
    assert D[0, 1] == 2.0 and D[0, 2] == 5.0


def test_bad_instance_files_are_named(tmp_path):
    bad = tmp_path / "bad.vrp"
    bad.write_text("NAME : bad\nDIMENSION : 3\nCAPACITY : 10\nNODE_COORD_SECTION\n1 0 0\n2 1 1\nDEMAND_SECTION\n1 0\n2 3\n3 4\n")
    with pytest.raises(InstanceError, match="NODE_COORD_SECTION has 2 rows, DIMENSION says 3"):
        read_vrp(bad)
    with pytest.raises(InstanceError, match="No such file"):
        read_vrp(tmp_path / "missing.vrp")
