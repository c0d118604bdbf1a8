# The router's verdict on a checkpoint tick, on /mission/checkpoint: the clock removes
# lost_uavs and grants the tick with plan_revision in force.
uint64 tick
uint32 plan_revision                # the latest revision, in force from its own tick
uint32[] lost_uavs                  # UAVs lost in the interval (scripted losses, shot down)
uint8[] lost_causes                 # why, one per UAV: UavLost.CAUSE_THREAT or CAUSE_EVENT
