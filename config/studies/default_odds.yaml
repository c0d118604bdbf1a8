# A study of the default mission: how likely does each policy serve every target when the
# threats shoot (attrition) and a sub-swarm may be lost in flight? `make study
# STUDY=config/studies/default_odds.yaml` (paths relative to this file).
name: default_odds
seed: 0                  # draw k of this study is the same flight on any machine
missions:
  - {mission: ../missions/default.yaml}          # on the mission's terrain (or terrain: DEM)
draws: 200               # per mission x policy x sweep point
policies: [adaptive, frozen]
draw:                    # what each draw draws, seeded by the study's seed and the draw id
  attrition: true
  lose_subswarm: {probability: 0.5, at_s: [300, 900]}
sweep:                   # any mission, formation (simulation.formation.*) or router field
  vehicles.capacity: [3, 5]
