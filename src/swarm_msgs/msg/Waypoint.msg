# One route waypoint.
geometry_msgs/Point position        # ENU metres, frame "map"; z = set clearance altitude above MSL if known
float64 clearance                   # metres above ground the vehicle should fly at this point
uint32 target_id                    # id of the mission target served here; TARGET_NONE for a turn point
uint32 TARGET_NONE = 4294967295
uint32 SEARCH_AREA = 4294967294     # flown over, no target: the centre of a search area (a revision's)
bool is_split_point                 # the sub-swarm may split off here (sausage-link layout)
