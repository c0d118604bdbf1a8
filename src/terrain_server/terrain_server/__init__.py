"""Terrain server: DEM loading, intervisibility, hideability and cost layers (ROS-free core)."""
