# bench-study's study: a short mission near the southern AAA site of the default terrain
# (attrition matters there) with a sub-swarm lost at a drawn time in half the draws.
name: short_odds
seed: 0
missions:
  - {mission: ../missions/study_short.yaml}
draws: 1000
policies: [adaptive]
draw:
  attrition: true
  lose_subswarm: {probability: 0.5, at_s: [60, 400]}
