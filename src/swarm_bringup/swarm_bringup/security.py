"""DDS Security for the mission graph: each process's enclave and its least-privilege grants.

ROS-free. The grants are written from sim_clock.topics, the module the nodes take their
names from: agent host k publishes only its own UAVs' states and its acks; only the router
publishes the plan; only the clock publishes ticks, /clock and /swarm/lost; planners serve
only their actions; the recorder reads (and writes the mission's result); the terrain server
serves its services and map topics. keystore.py turns them into signed permission files.

DDS names (the ROS 2 name mangling every rmw uses): topic /a/b is "rt/a/b"; a service /s is
the request topic "rq/sRequest" and the reply "rr/sReply"; an action /a is the services
/a/_action/{send_goal,cancel_goal,get_result} and the topics /a/_action/{feedback,status}."""
from dataclasses import dataclass, field

from sim_clock import topics

EVERY_STATE = topics.state_topic(0).replace("uav_0", "uav_*")      # a DDS permission pattern
ACTION_SERVICES = ("send_goal", "cancel_goal", "get_result")
ACTION_TOPICS = ("feedback", "status")


@dataclass
class Grants:
    """What one enclave may publish and subscribe, as DDS topic names (fnmatch patterns)."""
    publish: set = field(default_factory=set)
    subscribe: set = field(default_factory=set)

    def publishes(self, *names):
        self.publish.update("rt" + n for n in names)

    def subscribes(self, *names):
        self.subscribe.update("rt" + n for n in names)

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
        self.publishes("/rosout", "/parameter_events")
        self.publish.add("ros_discovery_info")
        self.subscribe.add("ros_discovery_info")
        if parameter_services:
            self.serves(f"{fqn}/*")


@dataclass(frozen=True)
class GraphShape:
    """The processes of one mission graph: UAVs split over agent hosts (graph.host_slices)
    and a planner pool."""
    num_uavs: int
    hosts: int
    planners: int


def host_uavs(shape: GraphShape):
    """The UAVs of each agent host, the launcher's rule (graph.host_slices)."""
    from .graph import host_slices
    return [range(first, first + count) for first, count in host_slices(shape.num_uavs, shape.hosts)]


def planner_names(shape: GraphShape):
    return [f"planner_{i}" for i in range(shape.planners)]


def graph_grants(shape: GraphShape) -> dict:
    """enclave name -> Grants, for every process of the mission graph."""
    grants = {}

    def enclave(name, node=None):
        g = grants[name] = Grants()
        g.is_node(node or f"/{name}")
        return g

    g = enclave("terrain_server", topics.TERRAIN_NODE)
    g.serves(topics.GET_TERRAIN, topics.QUERY_VISIBILITY)
    g.publishes(topics.TERRAIN_MARKERS, topics.TF_STATIC)

    for name in planner_names(shape):
        g = enclave(name, f"{topics.POOL_NAMESPACE}/{name}")
        g.calls(topics.GET_TERRAIN)
        g.publishes(topics.ANNOUNCE)
        for action in (topics.PLAN_TRIPLET, topics.PLAN_TRIPLETS):
            g.serves_action(topics.planner_action(name, action))

    g = enclave("router")
    g.calls(topics.GET_TERRAIN, topics.QUERY_VISIBILITY)
    g.subscribes(topics.ANNOUNCE, topics.CHECKPOINT_REQUEST, topics.LOST)
    g.publishes(topics.PLAN, topics.REVISIONS, topics.CHECKPOINT)
    for name in planner_names(shape):
        g.calls_action(topics.planner_action(name, topics.PLAN_TRIPLETS))

    g = enclave("sim_clock")
    g.publishes(topics.CLOCK, topics.TICK, topics.ROLLBACK, topics.LOST, topics.CHECKPOINT_REQUEST,
                topics.PROCESS_STATUS)
    g.subscribes(topics.ACK, topics.CHECKPOINT)

    for k, uavs in enumerate(host_uavs(shape)):
        g = enclave(f"agent_host_{k}")
        g.publishes(*(topics.state_topic(u) for u in uavs), topics.ACK, topics.PROCESS_STATUS)
        g.subscribes(EVERY_STATE, topics.TICK, topics.PLAN, topics.REVISIONS)
        g.calls(topics.GET_TERRAIN)

    g = enclave("recorder")
    g.subscribes(*topics.RECORDED)
    g.publishes(topics.RESULT, topics.PROCESS_STATUS)

    # the launcher's own node: it watches the graph come up and the mission fly
    g = enclave("mission_launcher")
    g.subscribes(topics.ANNOUNCE, topics.PLAN, topics.PROCESS_STATUS, topics.TICK)
    g.calls(topics.GET_TERRAIN)
    return grants


def harness_grants(shape: GraphShape, observer="swarm_observer") -> dict:
    """graph_grants and the test harness's observer (swarm_graph): it reads every state, the
    rollbacks and the processes' status."""
    grants = graph_grants(shape)
    g = grants[observer] = Grants()
    g.is_node(f"/{observer}")
    g.subscribes(EVERY_STATE, topics.ROLLBACK, topics.PROCESS_STATUS)
    return grants
