# The liveness benchmark's long mission (benchmarks/liveness): the shape of the held-out mission
# of issue 41 item 4 (110 UAVs in 5 sub-swarms of unequal size, two layers, warp, a real DEM,
# over 4,000 s of sim time), on SRTM N39W115: 14 targets on an ellipse about the depot, three
# to a route, each route over 100 km. Agents there subscribe to new neighbours late in the
# flight, when their writers hold more than 5,000 states each.
#   make mission MISSION=benchmarks/missions/long_haul.yaml TERRAIN=../shared/terrain/srtm3/N39W115.hgt
name: long_haul
depot: {lat: 39.50, lon: -114.50}
targets:
  - {lat: 39.5922, lon: -114.1130}
  - {lat: 39.7584, lon: -114.1896}
  - {lat: 39.8734, lon: -114.3278}
  - {lat: 39.9144, lon: -114.5000}
  - {lat: 39.8734, lon: -114.6722}
  - {lat: 39.7584, lon: -114.8104}
  - {lat: 39.5922, lon: -114.8870}
  - {lat: 39.4078, lon: -114.8870}
  - {lat: 39.2416, lon: -114.8104}
  - {lat: 39.1266, lon: -114.6722}
  - {lat: 39.0856, lon: -114.5000}
  - {lat: 39.1266, lon: -114.3278}
  - {lat: 39.2416, lon: -114.1896}
  - {lat: 39.4078, lon: -114.1130}
target_radius_m: 150.0
vehicles:
  capacity: 3
subswarm_uavs: [30, 26, 22, 18, 14]
weights: {alpha: 1.0, beta: 1.0, delta: 1000.0, lambda_kill: 3000.0, omega: 1.0}
router:
  population: 8
  generations: 4
  seed: 1
simulation:
  schedule: warp
  duration_s: 6000.0
  formation: {swarmHeight: 2}
