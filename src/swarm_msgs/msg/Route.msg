# The route of one sub-swarm.
uint32 subswarm_id                  # id of the sub-swarm that flies this route
uint32 num_uavs                     # number of UAVs assigned to the sub-swarm
uint32[] target_ids                 # order in which targets are visited (depot implicit at both ends)
Waypoint[] waypoints                # concatenated waypoints: first triplet's path, then each later mid-to-end part
# cost and risk count the first triplet's whole path, then each later triplet from its mid on
# (consecutive triplets overlap from the first's mid, 4.2.5)
float64 cost                        # weighted cost + risk, the router's objective
float64 risk                        # risk objective (eq. 3.2)
float64 length_m                    # flown length of the waypoint polyline, metres
uint32[] triplet_index              # for each triplet used: index into MissionPlan.triplets
# what the plan predicts of this route (router/predicted.py): the measures of its waypoint
# polyline on the planner's layers, and how long its sub-swarm's reference takes to fly it home
MeasuresOfMerit predicted           # path m, climb, detect, kill, terrain (hideability)
float64 predicted_cost              # their weighted cost + risk (the mission's weights)
float64 predicted_duration_s        # seconds from take-off to home
