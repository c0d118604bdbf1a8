# Synchronisation tick from the sim clock on /swarm/tick.
uint8 MODE_WARP = 0                 # optimistic: agents may advance `window` steps without waiting
uint8 MODE_SYNC = 1                 # conservative lock-step: one step, then ack
uint8 MODE_TURN_SYNC = 2            # lock-step while a sub-swarm turns at a waypoint

uint64 tick                         # index of the first step this tick grants
builtin_interfaces/Time sim_time    # sim time at the start of that step
float64 step_s                      # length of one step, seconds of sim time
uint8 mode                          # one of MODE_*
uint32 window                       # number of steps granted (1 in SYNC/TURN_SYNC)
uint64 epoch                        # incremented at each rollback; acks of older epochs are stale
uint32[] removed                    # UAVs removed (finished or lost) since the previous tick
uint32 plan_revision                # the plan revision in force from `tick` (0: the take-off plan)
