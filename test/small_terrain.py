"""The small synthetic terrain the system tests fly over (48 x 48 cells of 250 m, no
threats of its own): one home for its parameters."""
import yaml


def write_small_terrain(folder) -> str:
    """Write folder/terrain.yaml (its layer cache in folder/cache); its path."""
    (folder / "terrain.yaml").write_text(yaml.safe_dump({"terrain_server": {"ros__parameters": dict(
        terrain_source="synthetic", cell_size=250.0, synthetic_rows=48, synthetic_cols=48,
        synthetic_relief=300.0, synthetic_base=200.0, synthetic_seed=5, threats_file="",
        clearance=60.0, hideability_radius=1000.0, layer_cache_dir=str(folder / "cache"))}}))
    return str(folder / "terrain.yaml")
