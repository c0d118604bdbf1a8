"""DDS Security for the mission graph: each process's enclave and its least-privilege grants.

ROS-free. The grants are written from swarm_contracts.names, the module the nodes take their
names from: agent host k publishes only its own UAVs' states and its acks; only the router
publishes the plan; only the clock publishes ticks, /clock and /swarm/lost; planners serve
only their actions; the recorder reads (and writes the mission's result); the terrain server
serves its services and map topics. keystore.py turns them into signed permission files.

DDS names (the ROS 2 name mangling every rmw uses): topic /a/b is "rt/a/b"; a service /s is
the request topic "rq/sRequest" and the reply "rr/sReply"; an action /a is the services
/a/_action/{send_goal,cancel_goal,get_result} and the topics /a/_action/{feedback,status}."""
from dataclasses import dataclass, field

from swarm_contracts import names

EVERY_STATE = names.state_topic(0).replace("uav_0", "uav_*")      # a DDS permission pattern
ACTION_SERVICES = ("send_goal", "cancel_goal", "get_result")
ACTION_TOPICS = ("feedback", "status")


@dataclass
class Grants:
    """What one enclave may publish and subscribe, as DDS topic names (fnmatch patterns)."""
    publish: set = field(default_factory=set)
    subscribe: set = field(default_factory=set)

    def publishes(self, *topics):
        self.publish.update("rt" + n for n in topics)

    def subscribes(self, *topics):
        self.subscribe.update("rt" + n for n in topics)

    def serves(self, *services):
        for s in services:
            self.subscribe.add(f"rq{s}Request")
            self.publish.add(f"rr{s}Reply")

    def calls(self, *services):
        for s in services:
            self.publish.add(f"rq{s}Request")
            self.subscribe.add(f"rr{s}Reply")

    def serves_action(self, action):
        self.serves(*(f"{action}/_action/{s}" for s in ACTION_SERVICES))
        self.publishes(*(f"{action}/_action/{t}" for t in ACTION_TOPICS))

    def calls_action(self, action):
        self.calls(*(f"{action}/_action/{s}" for s in ACTION_SERVICES))
        self.subscribes(*(f"{action}/_action/{t}" for t in ACTION_TOPICS))

    def is_node(self, fqn, parameter_services=True):
        """What every rclpy node of this enclave needs: its log and parameter events, its own
        parameter and type-description services, the graph's discovery topic."""
        self.publishes(names.ROSOUT, names.PARAMETER_EVENTS)
        self.publish.add("ros_discovery_info")
        self.subscribe.add("ros_discovery_info")
        if parameter_services:
            self.serves(f"{fqn}/*")


@dataclass(frozen=True)
class GraphShape:
    """The processes of one mission graph: UAVs split over agent hosts (graph.host_slices)
    and a planner pool; consensus: the world node decides in flight (adaptive.allocation
    consensus), not the router."""
    num_uavs: int
    hosts: int
    planners: int
    consensus: bool = False


def host_uavs(shape: GraphShape):
    """The UAVs of each agent host, the launcher's rule (graph.host_slices)."""
    from .graph import host_slices
    return [range(first, first + count) for first, count in host_slices(shape.num_uavs, shape.hosts)]


def planner_names(shape: GraphShape):
    return [names.planner_name(i) for i in range(shape.planners)]


def graph_grants(shape: GraphShape) -> dict:
    """enclave name -> Grants, for every process of the mission graph."""
    grants = {}

    def enclave(name, node=None):
        g = grants[name] = Grants()
        g.is_node(node or f"/{name}")
        g.publishes(names.PROCESS_STATUS)        # every process says when it is ready (swarm_contracts.status)
        return g

    g = enclave(names.TERRAIN_SERVER, names.TERRAIN_NODE)
    g.serves(names.GET_TERRAIN, names.QUERY_VISIBILITY)
    g.publishes(names.TERRAIN_MARKERS, names.TF_STATIC)

    for name in planner_names(shape):
        g = enclave(name, f"{names.POOL_NAMESPACE}/{name}")
        g.calls(names.GET_TERRAIN)
        g.publishes(names.ANNOUNCE)
        for action in (names.PLAN_TRIPLET, names.PLAN_TRIPLETS):
            g.serves_action(names.planner_action(name, action))

    g = enclave(names.ROUTER)
    g.calls(names.GET_TERRAIN, names.QUERY_VISIBILITY)
    g.subscribes(names.ANNOUNCE)
    g.publishes(names.PLAN)
    # whoever decides in flight judges the clock's checkpoints and publishes the revisions
    g = enclave(names.WORLD) if shape.consensus else g
    if shape.consensus:
        g.calls(names.GET_TERRAIN)
        g.subscribes(names.PLAN)
    g.subscribes(names.CHECKPOINT_REQUEST, names.LOST)
    g.publishes(names.REVISIONS, names.CHECKPOINT)
    for name in planner_names(shape):
        g.calls_action(names.planner_action(name, names.PLAN_TRIPLETS))

    g = enclave(names.SIM_CLOCK)
    g.publishes(names.CLOCK, names.TICK, names.ROLLBACK, names.LOST, names.CHECKPOINT_REQUEST)
    g.subscribes(names.ACK, names.CHECKPOINT)

    for k, uavs in enumerate(host_uavs(shape)):
        g = enclave(names.agent_host_name(k))
        g.publishes(*(names.state_topic(u) for u in uavs), names.ACK)
        g.subscribes(EVERY_STATE, names.TICK, names.PLAN, names.REVISIONS)
        g.calls(names.GET_TERRAIN)

    g = enclave(names.RECORDER)
    g.subscribes(*names.RECORDED, names.PROCESS_STATUS)     # the launcher's reason when it stops the mission early
    g.publishes(names.RESULT)

    # the launcher's own node: it watches the graph come up and the mission fly
    g = enclave(names.LAUNCHER)
    g.subscribes(names.ANNOUNCE, names.PLAN, names.PROCESS_STATUS, names.TICK)
    g.calls(names.GET_TERRAIN)
    return grants


def harness_grants(shape: GraphShape, observer="swarm_observer") -> dict:
    """graph_grants and the test harness's observer (swarm_graph): it reads every state, the
    rollbacks and the processes' status."""
    grants = graph_grants(shape)
    g = grants[observer] = Grants()
    g.is_node(f"/{observer}")
    g.subscribes(EVERY_STATE, names.ROLLBACK, names.PROCESS_STATUS)
    return grants
