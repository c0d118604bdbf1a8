"""Wall-clock time-outs more than one process uses, in seconds (ROS-free): one value each."""

TERRAIN_S = 120.0               # a node's wait for the terrain server's layers at start-up
GOAL_S = 120.0                  # a planner goal with no progress (a triplet solved) is re-dispatched after this
STATUS_DELIVERY_S = 5.0         # a process about to exit waits this long at most for its status to be read
