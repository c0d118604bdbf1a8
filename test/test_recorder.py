"""The recorder on its own graph: a UAV's last states that reach it after the clock's end are
recorded, not cut off by the bag closing.

On a loaded machine a sample lost in transport holds back every later one of its topic until
its writer resends it, which can be after the clock's last tick and after the other topics ran
dry. Nothing after such a tail shows it missing, so the recorder waits for every UAV whose latest
state is neither its last (home, lost) nor of the last tick."""
import os
import time

from rclpy.duration import Duration

from swarm_bringup.bag import open_reader
from swarm_bringup.recorder import QUIET_S, TAIL_WAIT_S
from swarm_contracts import names
from swarm_contracts.qos import TICK_QOS, state_qos
from swarm_contracts.status import BAG_CLOSED, READY, StatusBoard
from swarm_msgs.msg import Tick, UavState
from uav_agent.ros_io import state_record, state_topic

STEP_S = 0.5
END_TICK = 11                   # the clock's end: the last states are of tick 10
HOME_AT = {0: 8, 1: 10}         # the tick of each UAV's last state (home)
HELD_FROM = 6                   # UAV 1's states from this tick on reach the recorder late


def uav_state(uav, tick):
    msg = UavState(uav_id=uav, tick=tick, epoch=0, subswarm_id=0,
                   mode=UavState.MODE_FINISHED if tick == HOME_AT[uav] else UavState.MODE_SYNC)
    msg.header.frame_id = "map"
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(tick * STEP_S * 1e9), 10 ** 9)
    return msg


def test_a_tail_that_comes_after_the_clock_end_is_recorded(ros_graph, tmp_path):
    graph, node = ros_graph
    board = StatusBoard(node)
    recorder = graph.start("swarm_bringup", "recorder", [
        "--ros-args", "-p", f"output_dir:={tmp_path}", "-p", "bag_name:=tail", "-p", "mission_name:=tail"])
    graph.spin_until(lambda: board.get(names.RECORDER, READY) is not None, "recorder", 30.0,
                     proc=recorder)
    ticks = node.create_publisher(Tick, names.TICK, TICK_QOS)
    states = {uav: node.create_publisher(UavState, state_topic(uav), state_qos(64)) for uav in HOME_AT}
    writers = [ticks, *states.values()]
    graph.spin_until(lambda: all(w.get_subscription_count() for w in writers), "the recorder's subscriptions",
                     30.0, proc=recorder)

    def send_tick(tick, window):
        ticks.publish(Tick(tick=tick, step_s=STEP_S, mode=Tick.MODE_SYNC, window=window, epoch=0))

    for tick in range(END_TICK):
        send_tick(tick, 1)
        for uav, publisher in states.items():
            if tick <= HOME_AT[uav] and not (uav == 1 and tick >= HELD_FROM):
                publisher.publish(uav_state(uav, tick))
    send_tick(END_TICK, 0)
    assert all(w.wait_for_all_acked(Duration(seconds=10.0)) for w in writers)
    # held back longer than the recorder's quiet before closing (QUIET_S, two flushes), well
    # within its wait for tails: the time is the fault here, no progress of the graph marks it
    pause_until = time.monotonic() + QUIET_S + 3.0
    graph.spin_until(lambda: time.monotonic() > pause_until, "a pause", QUIET_S + 10.0, proc=recorder)
    assert board.get(names.RECORDER, BAG_CLOSED) is None, "the bag closed before UAV 1's tail came"
    for tick in range(HELD_FROM, HOME_AT[1] + 1):
        states[1].publish(uav_state(1, tick))
    graph.spin_until(lambda: board.get(names.RECORDER, BAG_CLOSED) is not None,
                     "recorder (closing the bag)", TAIL_WAIT_S + 10.0, allowed_exits={recorder}, proc=recorder)
    closed = board.get(names.RECORDER, BAG_CLOSED)
    assert closed["states_never_recorded"] == 0, closed
    reader = open_reader(os.path.join(str(tmp_path), "tail"))
    recorded = {}
    for conn, _, data in reader.messages():
        if names.is_state_topic(conn.topic):
            uav, tick = state_record(bytes(data))[:2]
            recorded.setdefault(uav, []).append(tick)
    reader.close()
    assert recorded == {uav: list(range(home + 1)) for uav, home in HOME_AT.items()}, recorded
