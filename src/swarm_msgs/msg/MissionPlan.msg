# The router's result, latched (transient local) on /mission/plan.
std_msgs/Header header              # frame_id = "map"
string mission_name                 # from the mission YAML
string terrain_hash                 # content hash of the terrain and threat layers used
GridInfo grid                       # planning grid (its CRS places the map frame on the Earth)
Threat[] threats                    # the threat lay-down the plan was made against (the terrain server's)
geometry_msgs/Point depot           # ENU metres, where every sub-swarm starts and returns
geometry_msgs/Point[] targets       # ENU metres, indexed by target id
Route[] routes                      # one per sub-swarm
ParetoPoint[] triplets              # the chosen path of every triplet used by any route
float64 total_cost                  # sum of route costs
float64 total_risk                  # sum of route risks
uint32 generations                  # router generations run
float64 cache_hit_rate              # triplet cache hits / lookups over the run, [0, 1]
TripletFront[] fronts               # the Pareto archive of each triplet in `triplets`, same order
float64 target_radius_m             # a target is reached when a UAV of its sub-swarm passes this near, metres
# Time on target (thesis 7.2): the first UAVs of the sub-swarms serving tot_targets arrive
# together (tot_time_s NaN) or at tot_time_s; every agent times its sub-swarm's reference by
# the same rule (airspeed within the envelope, then a path stretch before the target).
uint32[] tot_targets                # target ids, at most one per route
float64 tot_time_s                  # sim time, s, or NaN for a simultaneous arrival
# Plan revisions in flight (/mission/revisions, every revision kept): revision r > 0 is the
# whole plan in force from in_force_tick on (routes of the revised sub-swarms start where
# their references are at that tick); 0 is the take-off plan on /mission/plan.
uint32 revision
uint64 in_force_tick
string cause                        # what made the router re-plan, e.g. "subswarm_gone+target_found"
uint32[] revised_subswarms          # sub-swarms whose route this revision replaces
uint32[] gone_subswarms             # sub-swarms with no UAV left flying
uint32[] dropped_targets            # targets no sub-swarm serves any more ...
string[] dropped_reasons            # ... and why (capacity, endurance, risk, unreachable, no sub-swarm left)
float64 replan_latency_s            # wall seconds from the clock's checkpoint request to this revision
