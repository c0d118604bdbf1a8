# The sim clock at a checkpoint tick (every scheduled sync), before it grants that tick, on
# /mission/checkpoint_request: what the router's monitor judges the interval by.
uint64 tick
uint32[] live                       # UAVs still live in the schedule, ascending
