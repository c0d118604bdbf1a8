# A mission on real terrain, in the world's coordinates: eastern Nevada, SRTM tile N38W115
# (../shared/terrain/srtm3/N38W115.hgt, or your own copy). Positions are WGS84 latitude and
# longitude in degrees (x/y map metres may be mixed in); heights come from the DEM (AMSL).
#   make mission MISSION=config/missions/nevada.yaml TERRAIN=../shared/terrain/srtm3/N38W115.hgt
# The terrain's own threats (config/terrain.yaml's threats_file) apply too.
name: nevada
depot: {lat: 38.40, lon: -114.45}
targets:
  - {lat: 38.47, lon: -114.36}
  - {lat: 38.49, lon: -114.50}
  - {lat: 38.33, lon: -114.36}
  - {lat: 38.31, lon: -114.53}
  - {lat: 38.43, lon: -114.37}
  - {lat: 38.45, lon: -114.57}
threats:        # known at take-off: planned around, like the terrain's
  - {name: sam_pioche, lat: 38.355, lon: -114.45, antenna_height: 8.0, detect_radius: 6000.0,
     kill_radius: 2500.0, lethality: 0.5}
target_radius_m: 150.0
vehicles:
  capacity: 2
subswarm_uavs: [8, 6, 6]
weights: {alpha: 1.0, beta: 1.0, delta: 1000.0, lambda_kill: 3000.0, omega: 1.0}
router:
  population: 8
  generations: 4
  seed: 1
simulation:
  schedule: warp
  duration_s: 1800.0
  formation: {swarmHeight: 1}
