# One neighbour as its owner sees it; carried inside UavState so that agents can find
# neighbours of neighbours (2-hop discovery) without global knowledge.
uint32 uav_id                       # neighbour's id
geometry_msgs/Point position        # neighbour's position at the owner's tick, ENU metres, frame "map"
