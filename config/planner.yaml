# ROS 2 parameter file of every planner of the pool (node names /planner_pool/<name>;
# `/**` applies it whatever name a planner is given with -r __node:=planner_N).
/**:
  ros__parameters:
    terrain_service: /terrain_server/get_terrain
    terrain_timeout: 120.0
    population: 50                 # thesis defaults: 50 x 50
    generations: 50
    p_add: 0.36                    # add slightly more likely than delete (thesis 3.1.1)
    p_delete: 0.30
    p_alter: 0.34
    init_spread: 5                 # +-5 cells around leg midpoints
    cells_per_init_point: 10.0
    alter_cells: 3
    selection_quota: [9, 7, 5, 2, 2]   # per quintile, best first: 25 of 50 survive
    archive_size: 100
    selection_rule: min_weighted   # min_weighted | min_cost | min_risk
    explore: segment_replace       # none | segment_replace (Xiao) | migrants
    explore_rate: 0.1
    polish_passes: 20              # local search after the MOEA (beyond the thesis); 0 = off
    polish_paths: 1
    polish_reach: 2
    guide_factor: 1                # seed the population with the lattice path: 1 on this grid, k > 1 on a
                                   # grid k times coarser, 0 off (the thesis; +6 ms a triplet when on)
    guide_margin: 14               # the guide's box: the triplet's box + 14 cells
    guide_reach: 1                 # the guide's moves: 1 = 8 headings (2 = 16: slower, same plans)
    knee_guides: [0.1, 0.3]        # more guides, risk weights x each (the front's knee, ~1.5 ms each); [0.0]: none
    # the vehicle: the formation's uavSpeed and maxBank (give the planner config/formation.yaml, or
    # the mission's, as a second --params-file; the launcher does), with this turn limit per waypoint
    turn_limit_deg: 45.0
    # default weights of eq. 3.1 / 3.2 (a goal with all-zero weights uses these)
    alpha: 1.0                     # per metre of path
    beta: 1.0                      # per metre climbed
    delta: 1000.0                  # per crossed cell seen by a threat
    lambda_kill: 3000.0            # per crossed cell in a kill ring, lethality-weighted
    omega: 1.0                     # per observer that sees a crossed cell
