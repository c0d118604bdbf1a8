"""The report's plots (PNG, matplotlib): the map of terrain, threats, routes and tracks; each
triplet's Pareto archive; the timeline; the swarm metrics (5.3.1) and the formation
measures over time. Sub-swarms in their colours (colours.py)."""
import numpy as np

from ..colours import TARGET, subswarm_hex


def mission_box(rec, margin=0.08, least_m=2000.0):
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


def plot_terrain(ax, rec):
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


def plot_map(rec, path):
    import matplotlib.pyplot as plt

    from swarm_msgs.msg import Waypoint
    fig, ax = plt.subplots(figsize=(8, 8))
    arrived = {t["target_id"]: t for t in (rec.result or {}).get("targets", [])}
    plot_terrain(ax, rec)
    if rec.plan is not None:
        for route in rec.plan.routes:
            pts = np.array([(w.position.x, w.position.y) for w in route.waypoints])
            ax.plot(pts[:, 0], pts[:, 1], "--", color=subswarm_hex(route.subswarm_id), lw=1.5,
                    label=f"sub-swarm {route.subswarm_id}: {route.num_uavs} UAVs, targets "
                          f"{list(route.target_ids)}")
        t = np.array([(p.x, p.y) for p in rec.plan.targets])
        if len(t):
            ax.scatter(t[:, 0], t[:, 1], marker="*", s=120, color=TARGET, edgecolor="k", zorder=5)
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
            ax.plot(rec.position[:, u, 0], rec.position[:, u, 1], color=subswarm_hex(rec.subswarm[u]),
                    lw=0.6, alpha=0.8)
    box = mission_box(rec)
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


def plot_fronts(rec, path, most=16):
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


def plot_timeline(rec, result, step_s, path):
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


def plot_metrics(metrics, path):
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


def terrain_ground(rec):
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


def plot_formation(fm, path):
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


