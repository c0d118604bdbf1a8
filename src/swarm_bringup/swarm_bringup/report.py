"""report: report.html and PNG plots of a mission bag (a recorded run or a replay).

  report BAG

Terrain with threats, planned routes and flown tracks per sub-swarm; the cost/risk points of
the triplets the plan uses (and which of them are Pareto-optimal); swarm metrics over time
(neighbourhood size, threshold violations, violation magnitude, fan-out, from the recorded
states with the offline metrics of 5.3.1); a summary: targets reached and when, plan cost
and risk, simulated time, wall time per stage (stages.json, written by the launcher)."""
import argparse
import html
import json
import math
import os
import sys

import numpy as np
import yaml

from sim_clock import topics
from sim_clock.protocol import voided_after
from uav_agent.targets import TARGET_RADIUS_M

from .bag import BagError, open_reader
from .outcome import Accounting, plan_routes, result_line, revision_of_plan


def _custom_data(bag_path) -> dict:
    """The custom_data of the bag's metadata.yaml (mission name, formation parameters)."""
    try:
        with open(os.path.join(bag_path, "metadata.yaml")) as handle:
            info = (yaml.safe_load(handle) or {}).get("rosbag2_bagfile_information") or {}
        return dict(info.get("custom_data") or {})
    except (OSError, yaml.YAMLError, AttributeError, TypeError, ValueError):
        return {}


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
        states = {}
        self.topics = {c.topic: c.msgtype for c in reader.connections}
        for conn, _, data in reader.messages():
            topic = conn.topic
            if topics.is_state_topic(topic):
                rec = state_record(data)
                key = (rec[0], rec[1])
                if key not in states or rec[2] >= states[key][2]:
                    states[key] = rec
            elif topic == topics.PLAN:
                self.plan = deserialize_message(data, MissionPlan)
            elif topic == topics.REVISIONS:
                self.revisions.append(deserialize_message(data, MissionPlan))
            elif topic == topics.CHECKPOINT:
                self.checkpoints.append(deserialize_message(data, Checkpoint))
            elif topic == topics.TERRAIN_MARKERS:
                self.terrain_markers = deserialize_message(data, MarkerArray)
            elif topic == topics.LOST:
                self.lost.append(deserialize_message(data, UavLost))
            elif topic == topics.ROLLBACK:
                r = deserialize_message(data, Rollback)
                rollbacks.append((int(r.to_tick), int(r.epoch)))
            elif topic == topics.TICK:
                t = deserialize_message(data, Tick)
                self.grants.append((t.tick, t.mode, t.window))
            elif topic == topics.RESULT:
                self.result = result_dict(deserialize_message(data, MissionResult))
        reader.close()
        self.stages = {}
        stages_path = os.path.join(bag_path, "stages.json")
        if os.path.exists(stages_path):
            with open(stages_path) as handle:
                self.stages = json.load(handle)
        # a state a rollback voided whose replacement the bag lacks (the recorder counts those
        # as never recorded) is no position of the flight: left out, its tick marked unrecorded
        voided = voided_after(rollbacks)
        stale = [k for k, rec in states.items() if k[1] > voided.get(rec[2], k[1])]
        for key in stale:
            del states[key]
        self.states_superseded = len(stale)
        if self.result is None and self.plan is not None and states:
            self.result = self._account(states)
        self._arrays(states)

    def _account(self, states):
        """A bag recorded without /mission/result: the recorder's rule, run on its states."""
        accounting = Accounting(plan_routes(self.plan), self.plan.target_radius_m)
        for revision in self.revisions:
            accounting.revise(*revision_of_plan(revision))
        for (uav, tick), rec in sorted(states.items()):
            accounting.observe(uav, rec[7], tick, rec[2], rec[3], rec[4], rec[9])
        for lost in self.lost:
            accounting.declare_lost(lost.uav_id, lost.cause)
        return accounting.result(_formation(self).simTimeInterval, tuple(self.plan.tot_targets), self.plan.tot_time_s)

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
        for (uav, tick), rec in states.items():
            i = index[tick]
            self.recorded[i, uav] = True
            self.position[i, uav] = rec[3:6]
            self.heading[i, uav] = rec[6]
            self.subswarm[uav] = rec[7]
            self.waypoint[i, uav] = rec[8]
            self.alive[i, uav] = rec[9] not in (UavState.MODE_FINISHED, UavState.MODE_LOST)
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


def _formation(recording):
    from terrain_server.params_file import parse_parameters
    from uav_agent.formation import Formation, formation_from_dict
    text = recording.custom.get("formation_yaml")
    if not text:
        return Formation()
    return formation_from_dict(parse_parameters(text, "bag formation"), where="bag formation")


def _mission_box(rec, margin=0.08, least_m=2000.0):
    """(x0, x1, y0, y1): the depot, the targets, the routes and the tracks, with a margin."""
    xy = []
    if rec.plan is not None:
        xy += [(rec.plan.depot.x, rec.plan.depot.y)] + [(p.x, p.y) for p in rec.plan.targets]
        xy += [(w.position.x, w.position.y) for r in rec.plan.routes for w in r.waypoints]
    if rec.num_uavs:
        flown = rec.position[:, :, :2].reshape(-1, 2)
        xy += [tuple(p) for p in flown[np.isfinite(flown[:, 0])][:: max(1, len(flown) // 5000)]]
    if not xy:
        return None
    xy = np.array(xy)
    (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
    pad = max(margin * max(x1 - x0, y1 - y0), least_m)
    return x0 - pad, x1 + pad, y0 - pad, y1 + pad


def _plot_terrain(ax, rec):
    if not rec.terrain_markers:
        return
    for m in rec.terrain_markers.markers:
        if m.ns == "terrain" and m.points:
            pts = np.array([(p.x, p.y, p.z) for p in m.points])
            tri = np.arange(len(pts)).reshape(-1, 3)
            ax.tripcolor(pts[:, 0], pts[:, 1], tri, pts[:, 2], cmap="terrain", shading="gouraud")
        elif m.type == m.LINE_STRIP and m.points:
            pts = np.array([(p.x, p.y) for p in m.points])
            ax.plot(pts[:, 0], pts[:, 1], color=(m.color.r, m.color.g, m.color.b), lw=1.0)


def _plot_map(rec, path):
    import matplotlib.pyplot as plt

    from swarm_msgs.msg import Waypoint
    fig, ax = plt.subplots(figsize=(8, 8))
    arrived = {t["target_id"]: t for t in (rec.result or {}).get("targets", [])}
    _plot_terrain(ax, rec)
    colours = plt.cm.tab10(np.arange(10))
    if rec.plan is not None:
        for i, route in enumerate(rec.plan.routes):
            pts = np.array([(w.position.x, w.position.y) for w in route.waypoints])
            ax.plot(pts[:, 0], pts[:, 1], "--", color=colours[i % 10], lw=1.5,
                    label=f"sub-swarm {route.subswarm_id}: {route.num_uavs} UAVs, targets "
                          f"{list(route.target_ids)}")
        t = np.array([(p.x, p.y) for p in rec.plan.targets])
        if len(t):
            ax.scatter(t[:, 0], t[:, 1], marker="*", s=120, color="gold", edgecolor="k", zorder=5)
            for k, (x, y) in enumerate(t):
                a = arrived.get(k)
                when = "" if a is None else (f" @ {a['first_s']:.0f} s" if a["reached"] else " NOT REACHED")
                ax.annotate(f"{k}{when}", (x, y), textcoords="offset points", xytext=(5, 5), fontsize=8,
                            bbox=dict(boxstyle="round,pad=0.15", fc="white", alpha=0.7, lw=0))
        ax.scatter([rec.plan.depot.x], [rec.plan.depot.y], marker="s", s=80, color="white",
                   edgecolor="k", zorder=5)
    centres = {(w.position.x, w.position.y) for r in rec.revisions for route in r.routes for w in route.waypoints
               if w.target_id == Waypoint.SEARCH_AREA}
    if centres:
        c = np.array(sorted(centres))
        ax.scatter(c[:, 0], c[:, 1], marker="o", s=90, facecolor="none", edgecolor="k", zorder=5,
                   label="search area centre (a revision's)")
    if rec.num_uavs:
        for u in range(0, rec.num_uavs, max(1, rec.num_uavs // 20)):
            ax.plot(rec.position[:, u, 0], rec.position[:, u, 1], color=colours[rec.subswarm[u] % 10],
                    lw=0.6, alpha=0.8)
    box = _mission_box(rec)
    if box is not None:
        ax.set_xlim(box[0], box[1])
        ax.set_ylim(box[2], box[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (east), m")
    ax.set_ylabel("y (north), m")
    ax.set_title("Terrain, threats, planned routes (dashed), flown tracks, first arrivals")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_fronts(rec, path, most=16):
    """One small panel per triplet of the plan: the planner's Pareto archive (cost against
    risk) with the chosen path marked; different triplets are different problems."""
    import matplotlib.pyplot as plt
    fronts = list(zip(rec.plan.fronts, rec.plan.triplets))[:most]
    cols = min(4, max(1, len(fronts)))
    rows = -(-len(fronts) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.4 * rows), squeeze=False)
    for ax in axes.ravel()[len(fronts):]:
        ax.axis("off")
    for ax, (front, chosen) in zip(axes.ravel(), fronts):
        if len(front.cost):
            order = np.argsort(front.cost)
            ax.plot(np.asarray(front.cost)[order], np.asarray(front.risk)[order], "o-", ms=3, lw=0.8,
                    color="tab:blue", label="archive")
        ax.plot([chosen.cost], [chosen.risk], "*", ms=12, color="tab:red", label="chosen")
        a, b, c = (("depot" if n == 0 else f"t{n - 1}") for n in front.nodes)
        ax.set_title(f"{a} > {b} > {c}", fontsize=8)
        ax.tick_params(labelsize=6)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=6)
    fig.supxlabel("cost (eq. 3.1)", fontsize=8)
    fig.supylabel("risk (eq. 3.2)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


ANIMATION_NUMBERS = 240000     # positions the animation page carries at most (page size)


def _write_animation(rec, out_dir, step_s, width_px=800):
    """animation.html: the flight over the terrain on a canvas with a time slider and a play
    button; everything embedded (the background as a data URI), no network. Opens at the
    time in its URL fragment, for example animation.html#t=600."""
    import base64
    import io

    import matplotlib.pyplot as plt
    box = _mission_box(rec)
    x0, x1, y0, y1 = box
    height_px = int(round(width_px * (y1 - y0) / (x1 - x0)))
    fig = plt.figure(figsize=(width_px / 100, height_px / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    _plot_terrain(ax, rec)
    if rec.plan is not None:
        for route in rec.plan.routes:
            pts = np.array([(w.position.x, w.position.y) for w in route.waypoints])
            ax.plot(pts[:, 0], pts[:, 1], "--", color="k", lw=0.8, alpha=0.6)
        t = np.array([(p.x, p.y) for p in rec.plan.targets])
        ax.scatter(t[:, 0], t[:, 1], marker="*", s=120, color="gold", edgecolor="k", zorder=5)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.axis("off")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    plt.close(fig)
    frames = max(2, min(400, ANIMATION_NUMBERS // max(1, 2 * rec.num_uavs)))
    index = np.unique(np.linspace(0, len(rec.ticks) - 1, frames).round().astype(int))
    positions = []
    for i in index:
        xy = np.where(rec.alive[i][:, None], rec.position[i, :, :2], np.nan)
        positions.append([None if not np.isfinite(v) else int(round(v)) for v in xy.ravel()])
    palette = [[int(255 * c) for c in plt.cm.tab10(k)[:3]] for k in range(10)]
    data = dict(box=[x0, x1, y0, y1], times=[float(rec.ticks[i] * step_s) for i in index], frames=positions,
                subswarm=[int(s) for s in rec.subswarm], palette=palette)
    page = os.path.join(out_dir, "animation.html")
    with open(page, "w") as handle:
        handle.write(ANIMATION_PAGE.replace("__DATA__", json.dumps(data, separators=(",", ":")))
                     .replace("__BACKGROUND__", base64.b64encode(buffer.getvalue()).decode())
                     .replace("__W__", str(width_px)).replace("__H__", str(height_px)))
    return page


ANIMATION_PAGE = """<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>Flight</title>
<style>body{font-family:sans-serif;margin:1em}canvas{border:1px solid #bbb;display:block}</style></head>
<body><h1>The flight</h1><canvas id='map' width='__W__' height='__H__'></canvas>
<p><input id='slider' type='range' min='0' value='0' style='width:__W__px'><br>
<button id='play'>play</button> <span id='clock'></span></p>
<script>
const data = __DATA__;
const canvas = document.getElementById('map'), ctx = canvas.getContext('2d');
const slider = document.getElementById('slider'), clock = document.getElementById('clock');
const [x0, x1, y0, y1] = data.box, W = canvas.width, H = canvas.height;
const background = new Image();
slider.max = data.frames.length - 1;
function draw(k) {
  ctx.drawImage(background, 0, 0, W, H);
  const p = data.frames[k];
  let flying = 0;
  for (let u = 0; 2 * u < p.length; u++) {
    if (p[2 * u] === null) continue;
    flying++;
    const c = data.palette[data.subswarm[u] % data.palette.length];
    ctx.fillStyle = 'rgb(' + c.join(',') + ')';
    ctx.beginPath();
    ctx.arc((p[2 * u] - x0) / (x1 - x0) * W, H - (p[2 * u + 1] - y0) / (y1 - y0) * H, 3, 0, 2 * Math.PI);
    ctx.fill();
  }
  clock.textContent = 't = ' + data.times[k].toFixed(0) + ' s, ' + flying + ' UAVs flying';
}
function frameAt(seconds) {
  let best = 0;
  data.times.forEach((t, k) => { if (Math.abs(t - seconds) < Math.abs(data.times[best] - seconds)) best = k; });
  return best;
}
slider.addEventListener('input', () => draw(+slider.value));
let timer = null;
document.getElementById('play').addEventListener('click', () => {
  if (timer) { clearInterval(timer); timer = null; return; }
  timer = setInterval(() => { slider.value = (+slider.value + 1) % data.frames.length; draw(+slider.value); }, 50);
});
background.onload = () => {
  const m = /t=([0-9.]+)/.exec(location.hash);
  slider.value = m ? frameAt(parseFloat(m[1])) : 0;
  draw(+slider.value);
};
background.src = 'data:image/png;base64,__BACKGROUND__';
</script></body></html>
"""


def _plot_timeline(rec, result, step_s, path):
    """The clock's modes over sim time, each target's first and last arrivals, the losses."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 2.8))
    colours = {0: "#cde8c8", 1: "#f7d08a", 2: "#e88f8f"}
    names = {0: "WARP", 1: "SYNC", 2: "TURN_SYNC"}
    for k, (tick, mode, window) in enumerate(rec.grants):
        end = rec.grants[k + 1][0] if k + 1 < len(rec.grants) else tick + max(window, 1)
        ax.axvspan(tick * step_s, end * step_s, ymin=0.0, ymax=0.15, color=colours.get(mode, "#ddd"), lw=0)
    for mode, name in names.items():
        ax.plot([], [], "s", color=colours[mode], label=name)
    targets = (result or {}).get("targets", [])
    for i, t in enumerate(targets):
        if t["reached"]:
            ax.plot([t["first_s"], t["last_s"]], [i + 1, i + 1], "-|", color="tab:green", lw=2)
        else:
            ax.plot([0], [i + 1], "x", color="tab:red")
    for lost in rec.lost:
        ax.axvline(lost.tick * step_s, color="tab:red", lw=1, ls="--")
    ax.set_yticks(range(1, len(targets) + 1))
    ax.set_yticklabels([f"t{t['target_id']} (s{t['subswarm_id']})" for t in targets], fontsize=6)
    ax.set_ylim(-0.5, len(targets) + 1)
    ax.set_xlabel("sim time, s")
    ax.set_title("Timeline: clock modes (band), arrivals at each target (first to last UAV), losses (dashed)",
                 fontsize=9)
    ax.legend(fontsize=6, loc="upper right", ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_metrics(metrics, path):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    t = metrics.time_s
    axes[0].plot(t, metrics.neighbourhood_size)
    axes[0].set_ylabel("neighbours / UAV")
    axes[1].plot(t, metrics.violation_fraction)
    axes[1].set_ylabel("violating pairs")
    axes[2].plot(t, metrics.violation_magnitude)
    axes[2].set_ylabel("violation, m")
    for s in range(metrics.fan_out.shape[1]):
        axes[3].plot(t, metrics.fan_out[:, s], label=f"sub-swarm {s}")
    axes[3].set_ylabel("fan-out, m")
    axes[3].legend(fontsize=7)
    _finish_time_plot(fig, axes, "Swarm metrics (5.3.1) over time", path)


def _terrain_ground(rec):
    """ground(x, y) interpolated on the terrain mesh of /terrain/markers, or None."""
    if not rec.terrain_markers:
        return None
    from matplotlib.tri import LinearTriInterpolator, Triangulation
    for mk in rec.terrain_markers.markers:
        if mk.ns == "terrain" and mk.points:
            pts = np.array([(p.x, p.y, p.z) for p in mk.points])
            xyz, inverse = np.unique(pts, axis=0, return_inverse=True)
            interpolate = LinearTriInterpolator(
                Triangulation(xyz[:, 0], xyz[:, 1], inverse.reshape(-1, 3)), xyz[:, 2])
            return lambda x, y: np.ma.filled(interpolate(x, y), np.nan)
    return None


def _plot_formation(fm, path):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
    t = fm.time_s
    axes[0].plot(t, fm.min_separation_within_m / fm.b, label="within a sub-swarm")
    axes[0].plot(t, fm.min_separation_between_m / fm.b, label="between sub-swarms")
    axes[0].axhline(0.5, color="r", lw=0.8, ls=":")
    axes[0].set_ylim(0.0, 3.0)                      # the region that matters: 0.5 b is a near miss
    axes[0].set_ylabel("nearest pair, b")
    axes[0].legend(fontsize=7)
    for s in range(fm.velocity_correlation.shape[1]):
        axes[1].plot(t, fm.velocity_correlation[:, s], label=f"sub-swarm {s}")
        axes[2].plot(t, fm.largest_cluster_fraction[:, s])
        axes[3].plot(t, fm.slot_error_p95_b[:, s])
    axes[1].set_ylabel("velocity correlation")
    axes[1].legend(fontsize=7)
    axes[2].set_ylabel("largest cluster")
    axes[3].set_ylabel("slot error p95, b")
    axes[4].plot(t, fm.min_agl_m)
    axes[4].set_ylabel("lowest AGL, m")
    _finish_time_plot(fig, axes, "Formation measures (Vasarhelyi et al. 2018) per sub-swarm", path)


def _finish_time_plot(fig, axes, title, path):
    """Grid, time axis and title of a stack of time series; written to `path`."""
    import matplotlib.pyplot as plt
    axes[-1].set_xlabel("simulated time, s")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def result_dict(msg) -> dict:
    """A MissionResult message as outcome.Accounting.result() gives it."""
    fields = ("target_radius_m", "all_targets_reached", "targets_total", "targets_reached", "uavs_total",
              "uavs_home", "uavs_lost", "uavs_lost_host", "uavs_lost_threat", "uavs_lost_event", "uavs_lost_timeout",
              "tot_arrival_spread_s", "tot_arrival_error_s")
    out = {k: getattr(msg, k, 0) for k in fields}      # a bag of older code has no uavs_lost_timeout
    out["lost_uav_ids"] = [int(u) for u in msg.lost_uav_ids]
    out["targets"] = [{k: getattr(t, k) for k in ("target_id", "subswarm_id", "reached", "first_s", "last_s",
                                                  "uavs", "closest_m", "dropped")} for t in msg.targets]
    return out


def _json_safe(value):
    """NaN and infinity (no pass, none seen) as JSON null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def read_result(bag_path):
    """The /mission/result recorded in a bag, as a dict, or None."""
    from rclpy.serialization import deserialize_message

    from swarm_msgs.msg import MissionResult
    reader = open_reader(bag_path)
    try:
        wanted = [c for c in reader.connections if c.topic == topics.RESULT]
        for _, _, data in reader.messages(connections=wanted) if wanted else ():
            return result_dict(deserialize_message(data, MissionResult))
    finally:
        reader.close()
    return None


def _target_positions(plan) -> dict:
    """target id -> its position as the mission gives it: lat, lon on a georeferenced terrain
    (terrain_server.geo), map metres on a synthetic one."""
    if plan is None or not plan.targets:
        return {}
    from terrain_server.geo import MapFrame
    frame = MapFrame.of(plan.grid)
    xy = np.array([(t.x, t.y) for t in plan.targets], float)
    if frame is None:
        return {t: f"({x:.0f}, {y:.0f}) m" for t, (x, y) in enumerate(xy)}
    lon, lat = frame.to_lonlat(xy[:, 0], xy[:, 1])
    return {t: f"{a:.6f}, {b:.6f}" for t, (b, a) in enumerate(zip(lon, lat))}


def write_report(bag_path, recording=None, fidelity=None) -> str:
    """report.html, its plots and summary.json in <bag>/report; returns the page's path.
    recording: the bag's Recording when the caller has read it already; fidelity: (the
    planner's Surface, the mission's Weights), for the predicted-against-flown table (the
    launcher has them; a bag alone has not the layers)."""
    import matplotlib
    matplotlib.use("Agg")
    rec = recording or Recording(bag_path)
    out_dir = os.path.join(bag_path, "report")
    os.makedirs(out_dir, exist_ok=True)
    step_s = _formation(rec).simTimeInterval
    images, animation, summary = _plots(rec, out_dir, step_s)
    result = rec.result or {}
    rows = _summary_rows(rec, result, summary, step_s)
    compared = predicted_against_flown(rec, *fidelity, step_s) if fidelity is not None else {}
    page = os.path.join(out_dir, "report.html")
    with open(page, "w") as handle:
        handle.write(_page(bag_path, rows, result, _target_rows(rec, result), _revisions_table(rec, step_s)
                           + _fidelity_table(compared), images, animation))
    with open(os.path.join(out_dir, "summary.json"), "w") as handle:
        json.dump(dict(rows=[list(map(str, r)) for r in rows], result=_json_safe(result), metrics=summary,
                       predicted_against_flown=_json_safe(compared)), handle, indent=1)
    return page


def predicted_against_flown(rec, surface, weights, step_s) -> dict:
    """sub-swarm -> dict(predicted, flown, error_pct) (router/predicted.py's FIELDS) of the
    take-off plan's routes and the recorded tracks."""
    from router.predicted import MEASURES, errors, flown
    if rec.plan is None or not len(rec.ticks):
        return {}
    flew = flown(surface, weights, rec.ticks, rec.position, rec.alive, rec.subswarm, step_s)
    out = {}
    for route in rec.plan.routes:
        s = int(route.subswarm_id)
        if s not in flew:
            continue
        m = route.predicted
        plan = dict(zip(MEASURES, (m.path, m.climb, m.detect, m.kill, m.terrain)), cost=route.predicted_cost,
                    duration_s=route.predicted_duration_s)
        out[s] = dict(predicted=plan, flown=flew[s], error_pct=errors(plan, flew[s]))
    return out


def _fidelity_table(compared) -> str:
    """The predicted-against-flown section (HTML), empty without it."""
    if not compared:
        return ""
    from router.predicted import FIELDS

    def cell(entry, k):
        error = entry["error_pct"][k]
        return (f"<td>{entry['predicted'][k]:.0f}</td><td>{entry['flown'][k]:.0f}</td>"
                f"<td>{'-' if error is None else f'{error:+.1f} %'}</td>")
    head = "".join(f"<th colspan='3'>{k}</th>" for k in FIELDS)
    sub = "<th>predicted</th><th>flown</th><th>error</th>" * len(FIELDS)
    rows = "".join(f"<tr><td>{s}</td>" + "".join(cell(e, k) for k in FIELDS) + "</tr>" for s, e in sorted(compared.items()))
    return ("<h2>Predicted against flown</h2><p>Per sub-swarm: the take-off plan's route measured on the planner's "
            "layers as its formation flies it (the slots around the formation's reference, each cell they enter; "
            "the reference home for the duration), against the mean of its UAVs' recorded tracks "
            "(router/predicted.py). Revised routes fly other paths than predicted here."
            f"</p><table><tr><th rowspan='2'>sub-swarm</th>{head}</tr><tr>{sub}</tr>{rows}</table>")


def _plots(rec, out_dir, step_s):
    """The PNG plots (map, fronts, timeline, swarm metrics, formation measures) and the
    animation: ([(file, caption)], the animation page or None, the metrics' summary)."""
    from uav_agent.formation import layout
    from uav_agent.metrics import formation_metrics, swarm_metrics
    formation = _formation(rec)
    images = []
    _plot_map(rec, os.path.join(out_dir, "map.png"))
    images.append(("map.png", "Terrain, threats, routes and tracks"))
    if rec.plan is not None and rec.plan.fronts:
        _plot_fronts(rec, os.path.join(out_dir, "fronts.png"))
        images.append(("fronts.png", "Pareto archive of each triplet the plan uses (chosen path: star)"))
    if rec.grants:
        _plot_timeline(rec, rec.result, step_s, os.path.join(out_dir, "timeline.png"))
        images.append(("timeline.png", "Timeline"))
    animation = _write_animation(rec, out_dir, step_s) if rec.num_uavs else None
    summary = {}
    if rec.num_uavs:
        stride = max(1, len(rec.ticks) // 600)         # at most 600 samples of the metrics
        sel = slice(None, None, stride)
        metrics = swarm_metrics(rec.ticks[sel], rec.position[sel], rec.heading[sel], rec.alive[sel],
                                rec.subswarm, formation.params(), step_s,
                                formation.sameSubswarmNeighbours)
        _plot_metrics(metrics, os.path.join(out_dir, "metrics.png"))
        images.append(("metrics.png", "Swarm metrics"))
        summary = metrics.summary()
        sizes = [int(np.sum(rec.subswarm == s)) for s in range(int(rec.subswarm.max()) + 1)]
        design = layout(formation, sizes).body
        fm = formation_metrics(rec.ticks[sel] // stride, rec.position[sel], rec.alive[sel],
                               rec.subswarm, design, formation.params(), step_s * stride,
                               _terrain_ground(rec), formation.sameSubswarmNeighbours)
        _plot_formation(fm, os.path.join(out_dir, "formation.png"))
        images.append(("formation.png", "Formation measures"))
        summary["formation"] = fm.summary()
    return images, animation, summary


def _summary_rows(rec, result, summary, step_s):
    """(label, value) rows of the summary table."""
    rows = [("Mission", rec.custom.get("mission_name", rec.plan.mission_name if rec.plan else "?")),
            ("UAVs", rec.num_uavs),
            ("Simulated time", f"{rec.ticks[-1] * step_s:.0f} s" if len(rec.ticks) else "none"),
            ("UAVs lost", ", ".join(str(m.uav_id) for m in rec.lost) or "none")]
    if rec.plan is not None:
        rows += [("Plan cost", f"{rec.plan.total_cost:.0f}"), ("Plan risk", f"{rec.plan.total_risk:.2f}"),
                 ("Router generations", rec.plan.generations),
                 ("Triplet cache hit rate", f"{rec.plan.cache_hit_rate:.1%}")]
    for key, value in rec.stages.items():
        if key.endswith("_s"):
            rows.append((f"Wall time: {key[:-2]}", f"{value} s"))
    if summary:
        rows += [("Mean neighbourhood size", f"{summary['mean_neighbourhood_size']:.2f}"),
                 ("Mean violation fraction", f"{summary['mean_violation_fraction']:.3f}"),
                 ("Mean violation magnitude", f"{summary['mean_violation_magnitude_m']:.1f} m")]
        f = summary["formation"]
        rows += [("Nearest pair in a sub-swarm / between sub-swarms",
                  f"{f['min_separation_b']:.2f} b / {f['min_separation_between_b']:.2f} b"),
                 ("Near-miss pairs (< 0.5 b) in / between sub-swarms",
                  f"{f['near_miss_pairs']} / {f['near_miss_pairs_between']}"),
                 ("Lowest velocity correlation", f"{f['velocity_correlation_min']:.3f}"),
                 ("Smallest largest-cluster fraction", f"{f['largest_cluster_fraction_min']:.3f}"),
                 ("Lowest neighbourhood retention", f"{f['neighbourhood_retention_min']:.3f}"),
                 ("Slot error p95", f"{f['slot_error_p95_b']:.3f} b"),
                 ("Lowest height above the terrain mesh", f"{f['min_agl_m']:.0f} m")]
    if result:
        rows.insert(1, ("Result", result_line(result)))
    return rows


def _target_rows(rec, result) -> str:
    """The rows of the target table (HTML): position, sub-swarm, verdict, first and last UAV."""
    where = _target_positions(rec.plan)

    def cells(t, a):
        def seconds(value):
            return "-" if not math.isfinite(value) else f"{value:.0f} s"
        closest = "-" if not math.isfinite(a["closest_m"]) else f"{a['closest_m']:.0f} m"
        verdict = "yes" if a["reached"] else (f"dropped: {a['dropped']}" if a.get("dropped") else "NOT REACHED")
        values = (t, where.get(t, "-"), a["subswarm_id"], verdict, seconds(a["first_s"]),
                  seconds(a["last_s"]), a["uavs"], closest)
        return "<tr>" + "".join(f"<td>{v}</td>" for v in values) + "</tr>"
    reached = {t["target_id"]: t for t in result.get("targets", [])}
    return "".join(cells(t, a) for t, a in sorted(reached.items()))


def _revisions_table(rec, step_s) -> str:
    """The plan revisions' section (HTML), empty for a mission planned once."""
    if not rec.revisions:
        return ""
    rows = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in (
            r.revision, f"{r.in_force_tick * step_s:.0f} s", r.cause, list(r.revised_subswarms),
            list(r.gone_subswarms) or "-",
            ", ".join(f"{t} ({why})" for t, why in zip(r.dropped_targets, r.dropped_reasons)) or "-",
            f"{r.replan_latency_s:.2f} s")) + "</tr>" for r in rec.revisions)
    return ("<h2>Plan revisions</h2><p>Each in force from its sim time on; every agent switched at that "
            "tick.</p><table><tr><th>revision</th><th>in force from</th><th>cause</th><th>re-planned "
            "sub-swarms</th><th>gone</th><th>dropped targets</th><th>re-plan latency (wall)</th></tr>"
            + rows + "</table>")


PAGE_STYLE = ("body{font-family:sans-serif;margin:2em;max-width:1000px}"
              "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 8px}"
              "img{max-width:100%;border:1px solid #ddd;margin:1em 0}")


def _page(bag_path, rows, result, target_rows, revisions, images, animation) -> str:
    """The report page (HTML) from its parts."""
    title = html.escape(str(rows[0][1]))
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>Mission report: {title}</title><style>{PAGE_STYLE}</style></head><body>"
            f"<h1>Mission report: {title}</h1>"
            f"<p>Bag: <code>{html.escape(os.path.abspath(bag_path))}</code></p>"
            + ("<p><a href='animation.html'>Animation of the flight</a> (a time slider over the terrain)</p>"
               if animation else "")
            + "<h2>Summary</h2><table>"
            + "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows)
            + "</table><h2>Targets</h2><p>Reached: a UAV of its sub-swarm passed within "
            + f"{result.get('target_radius_m', TARGET_RADIUS_M):.0f} m (horizontally)."
            + "</p><table><tr><th>target</th><th>position</th><th>sub-swarm</th><th>reached</th><th>first UAV</th>"
            "<th>last UAV</th><th>UAVs within</th><th>closest pass</th></tr>"
            + target_rows + "</table>" + revisions
            + "".join(f"<h2>{html.escape(cap)}</h2><img src='{src}' alt='{html.escape(cap)}'>" for src, cap in images)
            + "</body></html>")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    args = parser.parse_args(argv)
    try:
        print(write_report(args.bag))
    except BagError as exc:
        print(f"report: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
