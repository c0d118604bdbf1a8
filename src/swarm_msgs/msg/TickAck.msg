# An agent's acknowledgement on /swarm/ack.
uint8 FLAG_SYNC_REQUESTED = 1       # the agent must sync (angular change > pi/8 or period elapsed)
uint8 FLAG_WAYPOINT_REACHED = 2     # the agent reached a waypoint in this window
uint8 FLAG_FINISHED = 4             # the agent finished its route and was removed
uint8 FLAG_WAITING = 128            # not an ack: the agent is alive, waiting for neighbours' states

uint32 uav_id                       # who acknowledges
uint64 tick                         # last step index this agent has completed
uint64 epoch                        # epoch of the tick being acknowledged
uint8 flags                         # bit set of FLAG_*
uint64 sync_tick                    # with FLAG_SYNC_REQUESTED: first step at which the agent had to sync
uint32 subswarm_id                  # the agent's sub-swarm (turn-sync is per sub-swarm)
uint32 turns_passed                 # turn waypoints of its route passed at `tick`
