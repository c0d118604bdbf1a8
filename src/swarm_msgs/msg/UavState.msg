# State of one UAV after a simulation step; published on /swarm/uav_<id>/state.
uint8 MODE_WARP = 0                 # free flight between sync points
uint8 MODE_SYNC = 1                 # the swarm waits at a sync point
uint8 MODE_TURN_SYNC = 2            # from the first member reaching a waypoint until the last clears it
uint8 MODE_RETURNING = 3            # route done, flying back to base
uint8 MODE_FINISHED = 4             # landed / removed from the simulation
uint8 MODE_LOST = 5                 # declared lost by the sim clock

std_msgs/Header header              # stamp = sim time of this state; frame_id = "map"
uint32 uav_id                       # this UAV's id (0-based)
uint64 tick                         # simulation step index this state belongs to
uint64 epoch                        # clock epoch it was computed in (a rollback starts a new one)
geometry_msgs/Point position        # ENU metres, frame "map"
geometry_msgs/Vector3 velocity      # ENU m/s
float64 heading                     # rad, REP 103 yaw: 0 = east (+x), counter-clockwise positive
float64 climb_angle                 # rad, positive = climbing
float64 speed                       # m/s, ground speed magnitude
uint32 subswarm_id                  # sub-swarm this UAV belongs to
uint32 waypoint_index               # index of the next waypoint of its route
uint8 mode                          # one of MODE_*
NeighbourInfo[] neighbours          # current neighbours (at most 13) with their positions
