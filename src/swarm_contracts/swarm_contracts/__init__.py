"""The contracts between the mission's processes, one home each: names (nodes, topics,
services, actions, bag-only topics), qos (a profile per topic), status (ProcessStatus events
and how nodes start and end), exits (exit statuses), schedules, timeouts. names, exits,
schedules and timeouts import no ROS."""
