# The sim clock declared a UAV lost; /swarm/lost.
uint8 CAUSE_HOST = 0                # its agent stopped answering (no ack within the timeout: a host killed or crashed)
uint8 CAUSE_THREAT = 1              # shot down by a threat (attrition, judged by the router at a checkpoint)
uint8 CAUSE_EVENT = 2               # a scripted loss (the mission's events)
uint8 CAUSE_TIMEOUT = 3             # its agent said it waits (for a neighbour's state) but never completed its step
uint32 uav_id                       # lost UAV
uint64 tick                         # tick at which it was lost
builtin_interfaces/Time sim_time    # sim time of that tick
uint8 cause                         # one of CAUSE_*
string reason                       # human-readable detail, e.g. "no ack within 5.0 s"
