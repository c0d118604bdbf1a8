# The sim clock declared an agent lost (no ack within its timeout); /swarm/lost.
uint32 uav_id                       # lost UAV
uint64 tick                         # tick it failed to acknowledge
builtin_interfaces/Time sim_time    # sim time of that tick
string reason                       # human-readable cause, e.g. "no ack within 5.0 s"
