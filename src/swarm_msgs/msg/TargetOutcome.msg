# What the flight did at one mission target (in MissionResult).
uint32 target_id                    # index into MissionPlan.targets
uint32 subswarm_id                  # sub-swarm whose route serves it
bool reached                        # a UAV of that sub-swarm passed within MissionResult.target_radius_m
float64 first_s                     # sim time, s, the first of its UAVs passed within the radius (NaN: none)
float64 last_s                      # sim time, s, the last of them did (NaN: none)
uint32 uavs                         # how many of its UAVs passed within the radius
float64 closest_m                   # closest horizontal pass of any of its UAVs, metres (inf: none seen)
string dropped                      # why a plan revision dropped it (capacity, endurance, risk, ...); empty if not
