# One triplet of a PlanTriplets batch: plan start -> mid -> end (start == end: out-and-back).
geometry_msgs/Point start           # ENU metres, frame "map"
geometry_msgs/Point mid
geometry_msgs/Point end
uint64 seed                         # random seed; same seed, same result
string job_id                       # caller's id, echoed in the solution
