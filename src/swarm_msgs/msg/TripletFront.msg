# The Pareto archive of one triplet the plan uses (in MissionPlan.fronts): cost against risk
# of every non-dominated path the planner kept; the chosen one is MissionPlan.triplets[i].
uint32[] nodes                      # the triplet's node ids (start, mid, end); 0 = depot, k = target k - 1
float64[] cost                      # cost objective (eq. 3.1) of each archived path
float64[] risk                      # risk objective (eq. 3.2) of each archived path
