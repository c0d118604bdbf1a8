"""PNG figures of a planned triplet: the route over terrain with threat rings, and the
Pareto front (in the manner of thesis figures 6.1 to 6.5)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def route_and_front(path, layers, triplet, points, title=""):
    grid = layers.grid
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 6), gridspec_kw=dict(width_ratios=[1.25, 1]))
    extent = [grid.origin_x / 1e3, (grid.origin_x + grid.width) / 1e3,
              grid.origin_y / 1e3, (grid.origin_y + grid.height) / 1e3]
    im = ax.imshow(layers.elevation, extent=extent, cmap="terrain", origin="upper")
    fig.colorbar(im, ax=ax, label="elevation (m)", shrink=0.8)
    seen = np.ma.masked_where(layers.detect <= 0, layers.detect)
    ax.imshow(seen, extent=extent, cmap="Reds", alpha=0.35, origin="upper", vmin=0, vmax=3)
    angle = np.linspace(0, 2 * np.pi, 120)
    for t in layers.threats:
        for radius, style in ((t.detect_radius, "--"), (t.kill_radius, "-")):
            ax.plot((t.x + radius * np.cos(angle)) / 1e3, (t.y + radius * np.sin(angle)) / 1e3, style, color="darkred", lw=1)
        ax.plot(t.x / 1e3, t.y / 1e3, "^", color="darkred")
        ax.annotate(t.name, (t.x / 1e3, t.y / 1e3), color="darkred", fontsize=8)
    for p in triplet.pareto:
        ax.plot(p.waypoints[:, 0] / 1e3, p.waypoints[:, 1] / 1e3, color="grey", lw=0.6, alpha=0.5)
    w = triplet.chosen.waypoints
    ax.plot(w[:, 0] / 1e3, w[:, 1] / 1e3, "-o", color="navy", ms=3, lw=2, label="chosen path")
    for (x, y), label in zip(points, ("start", "mid", "end")):
        ax.plot(x / 1e3, y / 1e3, "s", color="black")
        ax.annotate(label, (x / 1e3, y / 1e3), xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.set_title(title or "route over terrain (red: cells seen by a threat)")
    ax.legend(loc="lower right")
    cost = [p.cost for p in triplet.pareto]
    risk = [p.risk for p in triplet.pareto]
    bx.plot(cost, risk, "o-", color="grey", label="Pareto archive")
    bx.plot(triplet.chosen.cost, triplet.chosen.risk, "*", ms=16, color="navy", label="chosen")
    bx.set_xlabel("cost (eq. 3.1)")
    bx.set_ylabel("risk (eq. 3.2)")
    bx.set_title(f"Pareto front ({len(triplet.pareto)} paths)")
    bx.grid(alpha=0.3)
    bx.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
