# The answer to one TripletJob of a PlanTriplets batch (the fields of PlanTriplet's result).
uint8 CODE_SOLVED = 0               # success: the path below
uint8 CODE_BAD_GOAL = 2             # this triplet cannot be planned: re-sending cannot help
bool success
uint8 code                          # one of CODE_*
string message                      # error text if not success
string job_id                       # echoed from the job
geometry_msgs/Point[] waypoints     # chosen path, ENU metres
uint32 mid_index                    # index of the mid point in waypoints
float64 full_cost                   # weighted cost of the whole path (router cost)
float64 half_cost                   # weighted cost from mid to end (4.2.5)
float64 half_risk                   # risk objective (eq. 3.2) from mid to end
float64 cost                        # cost objective of the chosen path (eq. 3.1)
float64 risk                        # risk objective of the chosen path (eq. 3.2)
MeasuresOfMerit measures            # the five measures of the chosen path
MeasuresOfMerit half_measures       # the five measures from mid to end
ParetoPoint[] pareto                # the Pareto archive (empty with omit_pareto)
float64[] pareto_cost               # cost objective of every archived path
float64[] pareto_risk               # risk objective of every archived path
float64 solve_time_s                # wall time spent solving this triplet, seconds
