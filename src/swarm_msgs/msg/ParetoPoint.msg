# One non-dominated path of a planner's Pareto archive.
float64 cost                        # cost objective (eq. 3.1)
float64 risk                        # risk objective (eq. 3.2)
MeasuresOfMerit measures            # the five measures of this path
geometry_msgs/Point[] waypoints     # ENU metres, frame "map"
