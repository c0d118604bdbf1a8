"""The mission graph's names, in one home: every node, topic, service and action, and the
topics only the bag has (the recorder writes them itself).

ROS-free. The nodes take their names from here, and so do the DDS Security permissions
(swarm_bringup.security), which grant each process exactly the names of its role: a name
changed here changes both; a name spelled anywhere else is one no permission file grants."""

# --- nodes (and the DDS Security enclaves of their processes) -----------------------------------
TERRAIN_SERVER = "terrain_server"
ROUTER = "router"
SIM_CLOCK = "sim_clock"
WORLD = "world"                          # the simulator's truth in flight and the leads' consensus
RECORDER = "recorder"
LAUNCHER = "mission_launcher"
AGENT_HOST = "agent_host"                # one agent host process; agent_host_name(k) in a mission
UAV_AGENT = "uav_agent"                  # a process flying one UAV
PLANNER = "planner"                      # a planner process; planner_name(k) in a mission

# --- the sim clock -------------------------------------------------------------------------------
TICK = "/swarm/tick"
CLOCK = "/clock"
ROLLBACK = "/swarm/rollback"
LOST = "/swarm/lost"
ACK = "/swarm/ack"
CHECKPOINT_REQUEST = "/mission/checkpoint_request"
CHECKPOINT = "/mission/checkpoint"
# --- the router ----------------------------------------------------------------------------------
PLAN = "/mission/plan"
REVISIONS = "/mission/revisions"
# --- the recorder --------------------------------------------------------------------------------
RESULT = "/mission/result"
# --- every process's lifecycle events (swarm_contracts.status) -----------------------------------
PROCESS_STATUS = "/process_status"
# --- the planner pool ----------------------------------------------------------------------------
POOL_NAMESPACE = "/planner_pool"
ANNOUNCE = "/planner_pool/announce"
PLAN_TRIPLET = "plan_triplet"            # each planner's actions, under its own node name
PLAN_TRIPLETS = "plan_triplets"
# --- the terrain server --------------------------------------------------------------------------
TERRAIN_NODE = f"/{TERRAIN_SERVER}"
GET_TERRAIN_SERVICE = "~/get_terrain"             # as the node creates it (private: follows a remap)
QUERY_VISIBILITY_SERVICE = "~/query_visibility"
GET_TERRAIN = f"{TERRAIN_NODE}/get_terrain"       # as a client calls it
QUERY_VISIBILITY = f"{TERRAIN_NODE}/query_visibility"
TERRAIN_MARKERS = "/terrain/markers"
TF_STATIC = "/tf_static"
# --- the UAV agents ------------------------------------------------------------------------------
SWARM_NAMESPACE = "/swarm"
# --- written into the bag by the recorder (no process publishes them) ---------------------------
ROUTE_MARKERS = "/mission/markers"       # routes, targets, depot (the plan in force)
MISSION_GEOJSON = "/mission/geojson"     # the same for Foxglove's Map panel (georeferenced terrain)
UAV_MARKERS = "/swarm/markers"           # the flying UAVs, one sphere list per sub-swarm
NEIGHBOURHOOD_SIZE = "/swarm/neighbourhood_size"
# --- frames (REP 103, REP 105): the map is ENU metres from the planning grid's south-west corner
MAP_FRAME = "map"
WORLD_FRAME = "world"
# --- ROS 2's own -----------------------------------------------------------------------------------
ROSOUT = "/rosout"
PARAMETER_EVENTS = "/parameter_events"
# what the recorder records (fnmatch patterns; its own /mission/result it writes directly)
RECORDED = ("/swarm/*", "/mission/*", "/terrain/*", TF_STATIC, CLOCK, ANNOUNCE)


def uav_node_name(uav: int) -> str:
    return f"uav_{uav}"


def state_topic(uav: int) -> str:
    """UAV `uav`'s state, published by its agent only."""
    return f"{SWARM_NAMESPACE}/{uav_node_name(uav)}/state"


STATE_PREFIX, STATE_SUFFIX = state_topic(0).split("0")


def is_state_topic(topic: str) -> bool:
    """Whether `topic` is a UAV's state topic (state_topic of some UAV)."""
    return state_topic_uav(topic) is not None


def state_topic_uav(topic: str):
    """The UAV whose state topic `topic` is, or None."""
    if not (topic.startswith(STATE_PREFIX) and topic.endswith(STATE_SUFFIX)):
        return None
    uav = topic[len(STATE_PREFIX):len(topic) - len(STATE_SUFFIX)]
    return int(uav) if uav.isdigit() else None


def subswarm_fix_topic(subswarm: int) -> str:
    """Sub-swarm `subswarm`'s centre as sensor_msgs/NavSatFix (bag only, georeferenced terrain)."""
    return f"{SWARM_NAMESPACE}/subswarm_{subswarm}/fix"


def planner_name(k: int) -> str:
    """The node name of planner k of a mission's pool."""
    return f"{PLANNER}_{k}"


def agent_host_name(k: int) -> str:
    """The node name of agent host k of a mission."""
    return f"{AGENT_HOST}_{k}"


def planner_action(planner: str, action: str) -> str:
    """A planner's action by its node name (planner_0) and the action (PLAN_TRIPLET(S))."""
    return f"{POOL_NAMESPACE}/{planner}/{action}"
