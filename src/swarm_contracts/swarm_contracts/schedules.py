"""The sim clock's schedules by name (ROS-free): how a mission, the clock node, the launcher
and the batch engine say which one flies."""

LOCKSTEP = "lockstep"           # conservative: one step a grant
WARP = "warp"                   # optimistic windows up to the next scheduled sync, rollback on an event
SCHEDULES = (LOCKSTEP, WARP)
