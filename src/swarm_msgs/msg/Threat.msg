# An air-defence threat.
string name                         # identifier, e.g. "sa6_north"
geometry_msgs/Point position        # ENU metres, frame "map"; z ignored (ground elevation is used)
float64 antenna_height              # radar antenna height above ground, metres
float64 detect_radius               # detection range, metres
float64 kill_radius                 # lethal range, metres (<= detect_radius)
float64 lethality                   # kill probability weight in [0, 1]
bool hidden                         # a pop-up threat: unknown to the plan until a UAV it sees reveals it
