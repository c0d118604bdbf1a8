# What a process of the mission has done, for the launcher and test harnesses, on
# /process_status (reliable, transient local, every event kept): machine-readable, written
# and read by swarm_contracts/status.py alone, never parsed out of log text.
string EVENT_READY = "ready"                        # every node once it serves, with figures of its start (the recorder: {"bag": path})
string EVENT_BAG_CLOSED = "bag_closed"              # recorder: {"bag", "messages", "topics", "states_never_recorded", ...}
string EVENT_SIMULATION_ENDED = "simulation_ended"  # sim clock: its run summary (sim_time_s, wall_s, step_s, epoch, lost, ...)
string EVENT_HOST_DONE = "host_done"                # agent host: {"most_state_subscriptions", "subscriptions_made", ...}
string EVENT_ABORTING = "aborting"                  # launcher: it stops the mission before its end: {"reason"}
string node                         # the node's name
string event                        # one of EVENT_*
string detail                       # a JSON object: the event's figures
