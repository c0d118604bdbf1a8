# The default mission re-tasked in flight by consensus: the sub-swarms' leads agree among
# themselves over their radio links (comms:), with no router on the ground in the loop.
# Spare capacity (5 targets a sub-swarm: the router's take-off plan flies 3 of the 4) and
# sub-swarm 1 lost by a scripted event at 240 s: the others take its targets over, told of
# the loss only by its silence. Map frame metres (x east, y north from the grid's south-west corner).
name: consensus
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
target_radius_m: 150.0
vehicles:
  capacity: 5
subswarm_uavs: [24, 20, 20, 16]
weights: {alpha: 1.0, beta: 1.0, delta: 1000.0, lambda_kill: 3000.0, omega: 1.0}
router: {population: 12, generations: 15, seed: 1}
simulation:
  schedule: warp
  duration_s: 3600.0
  formation: {swarmHeight: 2}
adaptive:
  allocation: consensus      # the leads decide in flight (central: the router, with a perfect view)
events:
  - {kind: lose_subswarm, subswarm: 1, at_s: 240.0}
comms:
  range_m: 30000.0           # a link's longest distance
  loss: 0.1                  # the chance a link loses a message
  delay_s: 0.5               # a hop's delay
  relay: true                # leads pass messages on
  line_of_sight: true        # over the terrain, with the earth's curvature
