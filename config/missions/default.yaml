# The embedded default mission: synthetic terrain (config/terrain.yaml), the threats of
# config/threats/default.yaml, 12 targets around the depot, 80 UAVs in 4 sub-swarms.
# Map frame metres (x east, y north from the grid's south-west corner).
name: default
depot: {x: 30000.0, y: 26000.0}
targets:
  - {x: 22000.0, y: 32000.0, demand: 1}
  - {x: 26000.0, y: 38000.0, demand: 1}
  - {x: 34000.0, y: 37000.0, demand: 1}
  - {x: 40000.0, y: 31000.0, demand: 1}
  - {x: 41000.0, y: 22000.0, demand: 1}
  - {x: 36000.0, y: 16000.0, demand: 1}
  - {x: 28000.0, y: 15000.0, demand: 1}
  - {x: 20000.0, y: 20000.0, demand: 1}
  - {x: 18000.0, y: 27000.0, demand: 1}
  - {x: 31000.0, y: 33000.0, demand: 1}
  - {x: 37000.0, y: 26000.0, demand: 1}
  - {x: 24000.0, y: 24000.0, demand: 1}
target_radius_m: 150.0   # a target is reached when a UAV of its sub-swarm passes this near (horizontal)
vehicles:
  capacity: 3            # targets a sub-swarm can serve
subswarm_uavs: [24, 20, 20, 16]   # UAVs of each sub-swarm, largest route first
weights: {alpha: 1.0, beta: 1.0, delta: 1000.0, lambda_kill: 3000.0, omega: 1.0}
router:
  population: 12
  generations: 15
  seed: 1
simulation:
  schedule: warp         # optimistic windows with rollback (lockstep: conservative)
  duration_s: 3600.0     # simulated seconds at most; the run ends when every UAV is home
  formation: {swarmHeight: 2}
