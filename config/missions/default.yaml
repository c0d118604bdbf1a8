# The embedded default mission: synthetic terrain (config/terrain.yaml), the threats of
# config/threats/default.yaml, 12 targets, 4 sub-swarms. Map frame metres (x east, y north).
name: default
depot: {x: 8000.0, y: 8000.0}
targets:
  - {x: 20000.0, y: 30000.0, demand: 1}
  - {x: 32000.0, y: 22000.0, demand: 1}
  - {x: 38000.0, y: 36000.0, demand: 1}
  - {x: 52000.0, y: 28000.0, demand: 1}
  - {x: 60000.0, y: 52000.0, demand: 1}
  - {x: 74000.0, y: 60000.0, demand: 1}
  - {x: 70000.0, y: 78000.0, demand: 1}
  - {x: 50000.0, y: 62000.0, demand: 1}
  - {x: 30000.0, y: 70000.0, demand: 1}
  - {x: 14000.0, y: 56000.0, demand: 1}
  - {x: 80000.0, y: 20000.0, demand: 1}
  - {x: 64000.0, y: 10000.0, demand: 1}
vehicles:
  capacity: 4            # targets a sub-swarm can serve
subswarm_uavs: [24, 20, 20, 16]   # UAVs of each sub-swarm, largest route first
weights: {alpha: 1.0, beta: 1.0, delta: 1000.0, lambda_kill: 3000.0, omega: 1.0}
router:
  population: 12
  generations: 15
  seed: 1
