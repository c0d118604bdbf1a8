"""The exit statuses of every executable of the mission (the nodes, the launcher and every
command-line tool). ROS-free."""

EXIT_OK = 0
EXIT_FAILED = 1                 # the launcher: a node failed (its log is printed); a tool: its work failed
EXIT_BAD_INPUT = 2              # bad parameters, options or input, refused with a message naming it
EXIT_INCOMPLETE = 3             # the launcher: the mission flew, its result is INCOMPLETE
EXIT_INTERRUPTED = 130          # Ctrl-C or SIGTERM: every process stopped
