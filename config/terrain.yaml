# ROS 2 parameter file of the terrain server (units: metres, REP 103).
terrain_server:
  ros__parameters:
    terrain_source: synthetic        # 'synthetic', 'plateaus', or a DEM path (DTED, SRTM .hgt, GeoTIFF)
    cell_size: 750.0                 # planning grid, metres (the thesis uses 750 m)
    synthetic_rows: 120              # 120 x 750 m = 90 km square
    synthetic_cols: 120
    synthetic_relief: 1200.0
    synthetic_base: 300.0
    synthetic_seed: 7
    threats_file: config/threats/default.yaml
    clearance: 60.0                  # set clearance, metres AGL (about 200 ft)
    hideability_radius: 7500.0       # R = 10 cells
    observer_height: 2.0
    curvature_coeff: 0.75            # 4/3-earth radio horizon
    layer_cache_dir: cache/terrain
    frame_id: map
