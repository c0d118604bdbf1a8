# bench-study's mission: five targets around the default terrain's southern AAA site
# (aaa_south, kill radius 4 km), three small sub-swarms, about 20 minutes of flight.
name: study_short
depot: {x: 40000.0, y: 12000.0}
targets:
  - {x: 44000.0, y: 16000.0}
  - {x: 47000.0, y: 12500.0}
  - {x: 43000.0, y: 21000.0}
  - {x: 51000.0, y: 15000.0}
  - {x: 37000.0, y: 18000.0}
vehicles: {capacity: 2}
subswarm_uavs: [6, 4, 4]
weights: {alpha: 1.0, beta: 1.0, delta: 1000.0, lambda_kill: 3000.0, omega: 1.0}
router: {population: 8, generations: 6, seed: 1}
simulation:
  schedule: warp
  duration_s: 2400.0
  formation: {swarmHeight: 1}
