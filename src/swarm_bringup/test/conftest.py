"""Fixtures the package's tests share."""
import pytest
import yaml


@pytest.fixture(scope="module")
def terrain(tmp_path_factory):
    """A small synthetic terrain (48 x 48 cells of 250 m, no threats of its own): its config file."""
    tmp = tmp_path_factory.mktemp("terrain")
    (tmp / "terrain.yaml").write_text(yaml.safe_dump({"terrain_server": {"ros__parameters": dict(
        terrain_source="synthetic", cell_size=250.0, synthetic_rows=48, synthetic_cols=48,
        synthetic_relief=300.0, synthetic_base=200.0, synthetic_seed=5, threats_file="",
        clearance=60.0, hideability_radius=1000.0, layer_cache_dir=str(tmp / "cache"))}}))
    return str(tmp / "terrain.yaml")
