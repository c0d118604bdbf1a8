# The router's result, latched (transient local) on /mission/plan.
std_msgs/Header header              # frame_id = "map"
string mission_name                 # from the mission YAML
string terrain_hash                 # content hash of the terrain and threat layers used
GridInfo grid                       # planning grid
geometry_msgs/Point depot           # ENU metres, where every sub-swarm starts and returns
geometry_msgs/Point[] targets       # ENU metres, indexed by target id
Route[] routes                      # one per sub-swarm
ParetoPoint[] triplets              # the chosen path of every triplet used by any route
float64 total_cost                  # sum of route costs
float64 total_risk                  # sum of route risks
uint32 generations                  # router generations run
float64 cache_hit_rate              # triplet cache hits / lookups over the run, [0, 1]
TripletFront[] fronts               # the Pareto archive of each triplet in `triplets`, same order
