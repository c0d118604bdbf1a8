"""report: report.html and PNG plots of a mission bag (a recorded run or a replay).

  report BAG

Terrain with threats, planned routes and flown tracks per sub-swarm; the cost/risk points of
the triplets the plan uses (and which of them are Pareto-optimal); swarm metrics over time
(neighbourhood size, threshold violations, violation magnitude, fan-out, from the recorded
states with the offline metrics of 5.3.1); a summary: targets reached and when, plan cost
and risk, simulated time, wall time per stage (stages.json, written by the launcher).
The package: recording (the bag read into named records), figures, animation, page."""
import argparse
import json
import math
import os
import sys

import numpy as np

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK

from ..bag import BagError
from . import figures
from .animation import write_animation
from .page import fidelity_table, page, revisions_table, summary_rows, target_rows
from .recording import Recording, read_result, recorded_formation, result_dict

__all__ = ["Recording", "read_result", "recorded_formation", "result_dict", "write_report", "main"]


def _json_safe(value):
    """NaN and infinity (no pass, none seen) as JSON null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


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
    step_s = recorded_formation(rec).simTimeInterval
    images, animation, summary = _plots(rec, out_dir, step_s)
    result = rec.result or {}
    rows = summary_rows(rec, result, summary, step_s)
    compared = _predicted_against_flown(rec, *fidelity, step_s) if fidelity is not None else {}
    path = os.path.join(out_dir, "report.html")
    with open(path, "w") as handle:
        handle.write(page(bag_path, rows, result, target_rows(rec, result), revisions_table(rec, step_s)
                          + fidelity_table(compared), images, animation))
    with open(os.path.join(out_dir, "summary.json"), "w") as handle:
        json.dump(dict(rows=[list(map(str, r)) for r in rows], result=_json_safe(result), metrics=summary,
                       predicted_against_flown=_json_safe(compared)), handle, indent=1)
    return path


def _predicted_against_flown(rec, surface, weights, step_s) -> dict:
    """router.predicted.against_flown of the bag's take-off plan and its recorded tracks."""
    from router.predicted import against_flown
    if rec.plan is None or not len(rec.ticks):
        return {}
    return against_flown(rec.plan.routes, surface, weights, rec.ticks, rec.position, rec.alive, rec.subswarm, step_s)


def _plots(rec, out_dir, step_s):
    """The PNG plots (map, fronts, timeline, swarm metrics, formation measures) and the
    animation: ([(file, caption)], the animation page or None, the metrics' summary)."""
    from uav_agent.formation import layout
    from uav_agent.metrics import formation_metrics, swarm_metrics
    formation = recorded_formation(rec)
    images = []
    figures.plot_map(rec, os.path.join(out_dir, "map.png"))
    images.append(("map.png", "Terrain, threats, routes and tracks"))
    if rec.plan is not None and rec.plan.fronts:
        figures.plot_fronts(rec, os.path.join(out_dir, "fronts.png"))
        images.append(("fronts.png", "Pareto archive of each triplet the plan uses (chosen path: star)"))
    if rec.grants:
        figures.plot_timeline(rec, rec.result, step_s, os.path.join(out_dir, "timeline.png"))
        images.append(("timeline.png", "Timeline"))
    animation = write_animation(rec, out_dir, step_s) if rec.num_uavs else None
    summary = {}
    if rec.num_uavs:
        stride = max(1, len(rec.ticks) // 600)         # at most 600 samples of the metrics
        sel = slice(None, None, stride)
        metrics = swarm_metrics(rec.ticks[sel], rec.position[sel], rec.heading[sel], rec.alive[sel],
                                rec.subswarm, formation.params(), step_s,
                                formation.sameSubswarmNeighbours)
        figures.plot_metrics(metrics, os.path.join(out_dir, "metrics.png"))
        images.append(("metrics.png", "Swarm metrics"))
        summary = metrics.summary()
        sizes = [int(np.sum(rec.subswarm == s)) for s in range(int(rec.subswarm.max()) + 1)]
        design = layout(formation, sizes).body
        fm = formation_metrics(rec.ticks[sel] // stride, rec.position[sel], rec.alive[sel],
                               rec.subswarm, design, formation.params(), step_s * stride,
                               figures.terrain_ground(rec), formation.sameSubswarmNeighbours)
        figures.plot_formation(fm, os.path.join(out_dir, "formation.png"))
        images.append(("formation.png", "Formation measures"))
        summary["formation"] = fm.summary()
    return images, animation, summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    args = parser.parse_args(argv)
    try:
        print(write_report(args.bag))
    except BagError as exc:
        print(f"report: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
