"""The mission graph's names: every topic, service and action the nodes use, in one home.

The nodes take their names from here, and so do the DDS Security permissions
(swarm_bringup.security), which grant each process exactly the names of its role: a name
changed here changes both, a name used outside this module is one no permission file grants.
sim_clock is the package every node package depends on, hence this module's home."""

# the sim clock
TICK = "/swarm/tick"
CLOCK = "/clock"
ROLLBACK = "/swarm/rollback"
LOST = "/swarm/lost"
ACK = "/swarm/ack"
CHECKPOINT_REQUEST = "/mission/checkpoint_request"
CHECKPOINT = "/mission/checkpoint"
# the router
PLAN = "/mission/plan"
REVISIONS = "/mission/revisions"
# the recorder
RESULT = "/mission/result"
# every process's lifecycle events (sim_clock.status)
PROCESS_STATUS = "/process_status"
# the planner pool
POOL_NAMESPACE = "/planner_pool"
ANNOUNCE = "/planner_pool/announce"
PLAN_TRIPLET = "plan_triplet"            # each planner's actions, under its own node name
PLAN_TRIPLETS = "plan_triplets"
# the terrain server
TERRAIN_NODE = "/terrain_server"
GET_TERRAIN = "/terrain_server/get_terrain"
QUERY_VISIBILITY = "/terrain_server/query_visibility"
TERRAIN_MARKERS = "/terrain/markers"
TF_STATIC = "/tf_static"
# what the recorder records (fnmatch patterns; its own /mission/result it writes directly)
RECORDED = ("/swarm/*", "/mission/*", "/terrain/*", TF_STATIC, CLOCK, ANNOUNCE)
# the UAV agents
SWARM_NAMESPACE = "/swarm"


def uav_node_name(uav: int) -> str:
    return f"uav_{uav}"


def state_topic(uav: int) -> str:
    """UAV `uav`'s state, published by its agent only."""
    return f"{SWARM_NAMESPACE}/{uav_node_name(uav)}/state"


def is_state_topic(topic: str) -> bool:
    """Whether `topic` is a UAV's state topic (state_topic of some UAV)."""
    return topic.startswith(f"{SWARM_NAMESPACE}/uav_") and topic.endswith("/state")


def planner_action(planner: str, action: str) -> str:
    """A planner's action by its node name (planner_0) and the action (PLAN_TRIPLET(S))."""
    return f"{POOL_NAMESPACE}/{planner}/{action}"
