# The mission's outcome, latched (transient local) on /mission/result by the recorder after
# the sim clock's last tick, and recorded in the bag.
std_msgs/Header header              # stamp = sim time of the last tick; frame_id = "map"
string mission_name
float64 target_radius_m             # capture radius a target is reached within, metres (horizontal)
bool all_targets_reached
uint32 targets_total
uint32 targets_reached
uint32 uavs_total                   # UAVs that published a state
uint32 uavs_home                    # UAVs that finished their route and returned
uint32 uavs_lost                    # UAVs the sim clock declared lost
uint32[] lost_uav_ids               # which, ascending
uint32 uavs_lost_host               # of them: their agent stopped answering (UavLost.CAUSE_HOST)
uint32 uavs_lost_threat             # shot down by a threat (CAUSE_THREAT)
uint32 uavs_lost_event              # lost by a scripted mission event (CAUSE_EVENT)
uint32 uavs_lost_timeout            # alive but stuck: waited for a state until the clock gave up (CAUSE_TIMEOUT)
TargetOutcome[] targets             # one per target of the plan, by target id
float64 tot_arrival_spread_s        # time on target: latest minus earliest first arrival at the timed targets (NaN: none)
float64 tot_arrival_error_s         # largest |first arrival - set time| at the timed targets (NaN: simultaneous or none)
string aborted                      # why the mission stopped before the sim clock's end ("": it flew to its end)
