"""What the report reads from a mission bag, into named records: the plan and its
revisions, the UAVs' states (the latest epoch of each tick; a rollback's voided states left
out) as arrays, the clock's grants, the losses, the recorder's result."""
import json
import os

import numpy as np
import yaml

from sim_clock.protocol import voided_after
from swarm_contracts import names

from ..bag import open_reader
from ..outcome import result_of_states


def _custom_data(bag_path) -> dict:
    """The custom_data of the bag's metadata.yaml (mission name, formation parameters)."""
    try:
        with open(os.path.join(bag_path, "metadata.yaml")) as handle:
            info = (yaml.safe_load(handle) or {}).get("rosbag2_bagfile_information") or {}
        return dict(info.get("custom_data") or {})
    except (OSError, yaml.YAMLError, AttributeError, TypeError, ValueError):
        return {}


RESULT_FIELDS = ("target_radius_m", "all_targets_reached", "targets_total", "targets_reached", "uavs_total",
                 "uavs_home", "uavs_lost", "uavs_lost_host", "uavs_lost_threat", "uavs_lost_event", "uavs_lost_timeout",
                 "tot_arrival_spread_s", "tot_arrival_error_s")
TARGET_FIELDS = ("target_id", "subswarm_id", "reached", "first_s", "last_s", "uavs", "closest_m", "dropped")


def result_dict(msg) -> dict:
    """A MissionResult message as outcome.Accounting.result() gives it (a bag of older code
    lacks the newer fields: their zero)."""
    out = {k: getattr(msg, k, 0) for k in RESULT_FIELDS}
    out["aborted"] = str(getattr(msg, "aborted", ""))
    out["lost_uav_ids"] = [int(u) for u in msg.lost_uav_ids]
    out["targets"] = [{k: getattr(t, k) for k in TARGET_FIELDS} for t in msg.targets]
    return out


def read_result(bag_path):
    """The /mission/result recorded in a bag, as a dict, or None."""
    from rclpy.serialization import deserialize_message

    from swarm_msgs.msg import MissionResult
    reader = open_reader(bag_path)
    try:
        wanted = [c for c in reader.connections if c.topic == names.RESULT]
        for _, _, data in reader.messages(connections=wanted) if wanted else ():
            return result_dict(deserialize_message(data, MissionResult))
    finally:
        reader.close()
    return None


def recorded_formation(recording):
    """The Formation the bag's mission flew (its metadata), or the defaults."""
    from terrain_server.params_file import parse_parameters
    from uav_agent.formation import Formation, formation_from_dict
    text = recording.custom.get("formation_yaml")
    if not text:
        return Formation()
    return formation_from_dict(parse_parameters(text, "bag formation"), where="bag formation")


class Recording:
    """What the report reads from a bag."""

    def __init__(self, bag_path):
        from rclpy.serialization import deserialize_message
        from visualization_msgs.msg import MarkerArray

        from swarm_msgs.msg import Checkpoint, MissionPlan, MissionResult, Rollback, Tick, UavLost
        from uav_agent.ros_io import state_record

        reader = open_reader(bag_path)
        self.path = bag_path
        self.custom = _custom_data(bag_path)
        self.plan = None
        self.terrain_markers = None
        self.lost = []
        self.result = None              # the recorder's /mission/result, as a dict
        self.grants = []                # (tick, mode, window) of every /swarm/tick
        self.revisions = []             # MissionPlan of every plan revision (/mission/revisions)
        self.checkpoints = []           # the router's Checkpoint verdicts (/mission/checkpoint)
        rollbacks = []                  # (to_tick, new epoch) of every /swarm/rollback
        states = {}                     # (uav, tick) -> StateRecord of the latest epoch
        decoders = {names.PLAN: (MissionPlan, lambda m: setattr(self, "plan", m)),
                    names.REVISIONS: (MissionPlan, self.revisions.append),
                    names.CHECKPOINT: (Checkpoint, self.checkpoints.append),
                    names.TERRAIN_MARKERS: (MarkerArray, lambda m: setattr(self, "terrain_markers", m)),
                    names.LOST: (UavLost, self.lost.append),
                    names.ROLLBACK: (Rollback, lambda r: rollbacks.append((int(r.to_tick), int(r.epoch)))),
                    names.TICK: (Tick, lambda t: self.grants.append((t.tick, t.mode, t.window))),
                    names.RESULT: (MissionResult, lambda m: setattr(self, "result", result_dict(m)))}
        self.topics = {c.topic: c.msgtype for c in reader.connections}
        for conn, _, data in reader.messages():
            if names.is_state_topic(conn.topic):
                rec = state_record(data)
                key = (rec.uav, rec.tick)
                if key not in states or rec.epoch >= states[key].epoch:
                    states[key] = rec
            elif conn.topic in decoders:
                kind, keep = decoders[conn.topic]
                keep(deserialize_message(data, kind))
        reader.close()
        self.stages = {}
        stages_path = os.path.join(bag_path, "stages.json")
        if os.path.exists(stages_path):
            with open(stages_path) as handle:
                self.stages = json.load(handle)
        # a state a rollback voided whose replacement the bag lacks (the recorder counts those
        # as never recorded) is no position of the flight: left out, its tick marked unrecorded
        voided = voided_after(rollbacks)
        stale = [k for k, rec in states.items() if rec.tick > voided.get(rec.epoch, rec.tick)]
        for key in stale:
            del states[key]
        self.states_superseded = len(stale)
        if self.result is None and self.plan is not None and states:
            # a bag recorded without /mission/result: the recorder's rule, run on its states
            self.result = result_of_states(self.plan, self.revisions, states.values(), self.lost,
                                           recorded_formation(self).simTimeInterval)
        self._arrays(states)

    def _arrays(self, states):
        from swarm_msgs.msg import UavState
        if not states:
            self.ticks = np.zeros(0, dtype=int)
            self.num_uavs = 0
            return
        uavs = sorted({k[0] for k in states})
        ticks = sorted({k[1] for k in states})
        self.num_uavs = max(uavs) + 1
        index = {t: i for i, t in enumerate(ticks)}
        T, n = len(ticks), self.num_uavs
        self.ticks = np.array(ticks)
        self.position = np.full((T, n, 3), np.nan)
        self.heading = np.zeros((T, n))
        self.alive = np.zeros((T, n), dtype=bool)
        self.waypoint = np.zeros((T, n), dtype=int)
        self.subswarm = np.zeros(n, dtype=int)
        self.recorded = np.zeros((T, n), dtype=bool)     # a state of this tick is in the bag (not filled in)
        for rec in states.values():
            i = index[rec.tick]
            self.recorded[i, rec.uav] = True
            self.position[i, rec.uav] = (rec.x, rec.y, rec.z)
            self.heading[i, rec.uav] = rec.heading
            self.subswarm[rec.uav] = rec.subswarm
            self.waypoint[i, rec.uav] = rec.waypoint
            self.alive[i, rec.uav] = rec.mode not in (UavState.MODE_FINISHED, UavState.MODE_LOST)
        # a UAV keeps its last position (and is not alive) after it finished
        for u in range(n):
            last = None
            for i in range(T):
                if np.isnan(self.position[i, u, 0]):
                    if last is not None:
                        self.position[i, u] = self.position[last, u]
                        self.waypoint[i, u] = self.waypoint[last, u]
                else:
                    last = i
