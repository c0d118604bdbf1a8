"""The report page (HTML): the summary, the targets, the plan revisions, predicted against
flown, the plots; filled into templates/report.html."""
import html
import math
import os
from string import Template

import numpy as np

from uav_agent.targets import TARGET_RADIUS_M

from ..outcome import result_line
from .templates import template


def target_positions(plan) -> dict:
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


def fidelity_table(compared) -> str:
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


def summary_rows(rec, result, summary, step_s):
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


def target_rows(rec, result) -> str:
    """The rows of the target table (HTML): position, sub-swarm, verdict, first and last UAV."""
    where = target_positions(rec.plan)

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


def revisions_table(rec, step_s) -> str:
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


def page(bag_path, rows, result, target_rows, sections, images, animation) -> str:
    """The report page (HTML) from its parts."""
    return Template(template("report.html")).substitute(
        title=html.escape(str(rows[0][1])), bag=html.escape(os.path.abspath(bag_path)),
        animation_link=("<p><a href='animation.html'>Animation of the flight</a> (a time slider over the terrain)</p>"
                        if animation else ""),
        summary_rows="".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows),
        target_radius=f"{result.get('target_radius_m', TARGET_RADIUS_M):.0f}", target_rows=target_rows,
        sections=sections,
        images="".join(f"<h2>{html.escape(cap)}</h2><img src='{src}' alt='{html.escape(cap)}'>" for src, cap in images))
