"""export: a mission bag's plan and flight as files a GIS, a ground station or an autopilot
loads, written to <bag>/export/ (exports.py has the formats):
  export BAG [--format geojson,kml,qgc,mavlink]
routes.geojson (routes of every revision, targets, depot, threat rings), tracks.geojson
(each UAV's flown track, every 10 s of flight), routes.kml (all of it), and per sub-swarm
subswarm_<k>.plan (QGroundControl) and subswarm_<k>.waypoints (QGC WPL 110) of its take-off
route. Needs a georeferenced terrain (a DEM): a synthetic terrain has no place on the Earth."""
import argparse
import os
import sys

import numpy as np

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK

from .exports import FORMATS, ExportMission, ExportRoute, write_exports

TRACK_PERIOD_S = 10.0


class ExportError(RuntimeError):
    pass


def routes_of(plan, revision=0, in_force_tick=0, only=None) -> list:
    """ExportRoutes of a MissionPlan (only: the sub-swarm ids to take, default all)."""
    from swarm_msgs.msg import Waypoint
    out = []
    for r in plan.routes:
        if only is not None and int(r.subswarm_id) not in only:
            continue
        points = np.array([(w.position.x, w.position.y, w.position.z) for w in r.waypoints], float).reshape(-1, 3)
        target_at = [-1 if w.target_id in (Waypoint.TARGET_NONE, Waypoint.SEARCH_AREA) else int(w.target_id)
                     for w in r.waypoints]
        out.append(ExportRoute(int(r.subswarm_id), int(r.num_uavs), points, target_at, revision, in_force_tick,
                               float(r.cost), float(r.risk), float(r.length_m)))
    return out


def depot_ground(plan) -> float:
    """The ground under the depot, AMSL: the first waypoint (the depot's cell, at the set
    clearance over it) less that clearance."""
    first = plan.routes[0].waypoints[0] if plan.routes and plan.routes[0].waypoints else None
    return float(first.position.z - first.clearance) if first is not None else float(plan.depot.z)


def plan_mission(plan, routes, **flown) -> ExportMission:
    """The ExportMission of a MissionPlan (its depot, targets, threats and target radius) with
    `routes` (ExportRoutes) and what was flown (reached, tracks, track_period_s), if known."""
    threats = [dict(name=t.name, x=t.position.x, y=t.position.y, detect_radius=t.detect_radius,
                    kill_radius=t.kill_radius, lethality=t.lethality) for t in plan.threats]
    return ExportMission(plan.mission_name, (plan.depot.x, plan.depot.y, depot_ground(plan)),
                         np.array([(t.x, t.y) for t in plan.targets], float).reshape(-1, 2), routes, threats,
                         float(plan.target_radius_m), **flown)


def export_mission(recording, step_s, track_period_s=TRACK_PERIOD_S) -> ExportMission:
    """The ExportMission of a report.Recording: the take-off routes and every revision's."""
    plan = recording.plan
    routes = routes_of(plan)
    for rev in recording.revisions:
        routes += routes_of(rev, int(rev.revision), int(rev.in_force_tick), only=set(rev.revised_subswarms))
    result = recording.result or {}
    reached = {int(t["target_id"]): bool(t["reached"]) for t in result.get("targets", [])}
    tracks = {}
    if recording.num_uavs:
        every = max(1, int(round(track_period_s / step_s)))
        keep = (recording.ticks % every) == 0
        for u in range(recording.num_uavs):
            rows = keep & recording.alive[:, u]
            tracks[u] = (int(recording.subswarm[u]), recording.position[rows, u])
    return plan_mission(plan, routes, reached=reached, tracks=tracks, track_period_s=track_period_s)


def export_bag(bag_path, formats=FORMATS, out_dir=None, recording=None) -> list:
    """Write the exports of a bag; returns the files written. ExportError when the bag has
    no plan or its terrain has no geographic reference. recording: the bag's Recording when
    the caller has read it already."""
    from terrain_server.geo import MapFrame

    from .report import Recording, recorded_formation
    recording = recording or Recording(bag_path)
    if recording.plan is None:
        raise ExportError(f"{bag_path}: no /mission/plan in the bag")
    frame = MapFrame.of(recording.plan.grid)
    if frame is None:
        raise ExportError(f"{bag_path}: the mission flew on synthetic terrain (CRS 'local'): it has no place on the "
                          "Earth to export; fly it on a DEM (make mission TERRAIN=...)")
    mission = export_mission(recording, recorded_formation(recording).simTimeInterval)
    return write_exports(mission, frame, out_dir or os.path.join(bag_path, "export"), formats)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    parser.add_argument("--format", default=",".join(FORMATS),
                        help=f"comma-separated, of {', '.join(FORMATS)} (default: all)")
    parser.add_argument("--output", help="directory (default: <bag>/export)")
    args = parser.parse_args(argv)
    formats = [f for f in args.format.split(",") if f]
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        print(f"export: error: --format {args.format}: expected some of {', '.join(FORMATS)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .bag import BagError
    try:
        written = export_bag(args.bag, formats, args.output)
    except (ExportError, BagError) as exc:
        print(f"export: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    for path in written:
        print(f"export: {path}")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
