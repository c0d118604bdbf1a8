# A planner announces itself on /planner_pool/announce (transient local).
uint8 STATE_STARTING = 0
uint8 STATE_IDLE = 1
uint8 STATE_BUSY = 2
uint8 STATE_SHUTDOWN = 3

builtin_interfaces/Time stamp       # when this announcement was made (wall or sim time)
string name                         # planner name, e.g. "planner_3"
string action_name                  # fully qualified action, e.g. /planner_pool/planner_3/plan_triplet
string batch_action_name            # its PlanTriplets action, e.g. /planner_pool/planner_3/plan_triplets
uint8 state                         # one of STATE_*
string terrain_hash                 # content hash of the layers this planner uses
string settings_hash                # hash of the planner settings, vehicle and algorithm version
float64 turn_limit                  # largest heading change at a waypoint, rad (the vehicle model)
float64 min_leg_m                   # shortest leg that holds the turn arcs at both its ends, metres
string host                         # host name the planner runs on
uint32 goals_done                   # number of goals completed so far
uint32 jobs_done                    # number of triplets solved so far (announced after each, state busy)
