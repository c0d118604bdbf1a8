"""QoS of the mission's topics, one profile each, the one home of every process's (the
terrain server, the planners and their pool, the router, the clock, the agents, the mission
launcher; the recorder and the player match whatever the publishers offer)."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# /swarm/tick: the current grant, latched so a late agent gets it
TICK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
# /swarm/lost, /swarm/rollback: every event kept for late joiners and the recorder
EVENT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
# /clock
CLOCK_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# /mission/plan, /terrain/markers, /tf_static and other latched single messages
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
# /planner_pool/announce: each planner's latest idle/busy state latched for a late pool; the
# reader keeps a burst of them (several planners change state at once)
ANNOUNCE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)


def state_qos(depth: int) -> QoSProfile:
    """UAV state topics: reliable and transient local, so a new neighbour subscription gets the
    latest states at once; deep enough that no state of an optimistic window is overwritten
    before its readers took it."""
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def ack_qos(num_uavs: int) -> QoSProfile:
    """/swarm/ack: each agent's latest ack is latched (the clock may start after the agents'
    ready acks); the reader keeps one ack of every agent of a burst."""
    return QoSProfile(depth=max(64, 2 * num_uavs), reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
