"""animation.html: the flight on a canvas over the terrain, with a time slider and a play
button; everything embedded (no network). The page is a template of this package."""
import json
import os

import numpy as np

from ..colours import TAB10, TARGET, subswarm_rgb
from .figures import mission_box, plot_terrain
from .templates import template

ANIMATION_NUMBERS = 240000     # positions the animation page carries at most (page size)


def write_animation(rec, out_dir, step_s, width_px=800):
    """animation.html: the flight over the terrain on a canvas with a time slider and a play
    button; everything embedded (the background as a data URI), no network. Opens at the
    time in its URL fragment, for example animation.html#t=600."""
    import base64
    import io

    import matplotlib.pyplot as plt
    box = mission_box(rec)
    x0, x1, y0, y1 = box
    height_px = int(round(width_px * (y1 - y0) / (x1 - x0)))
    fig = plt.figure(figsize=(width_px / 100, height_px / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    plot_terrain(ax, rec)
    if rec.plan is not None:
        for route in rec.plan.routes:
            pts = np.array([(w.position.x, w.position.y) for w in route.waypoints])
            ax.plot(pts[:, 0], pts[:, 1], "--", color="k", lw=0.8, alpha=0.6)
        t = np.array([(p.x, p.y) for p in rec.plan.targets])
        ax.scatter(t[:, 0], t[:, 1], marker="*", s=120, color=TARGET, edgecolor="k", zorder=5)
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
    palette = [[int(round(255 * c)) for c in subswarm_rgb(k)] for k in range(len(TAB10))]
    data = dict(box=[x0, x1, y0, y1], times=[float(rec.ticks[i] * step_s) for i in index], frames=positions,
                subswarm=[int(s) for s in rec.subswarm], palette=palette)
    page = os.path.join(out_dir, "animation.html")
    with open(page, "w") as handle:
        handle.write(template("animation.html").replace("__DATA__", json.dumps(data, separators=(",", ":")))
                     .replace("__BACKGROUND__", base64.b64encode(buffer.getvalue()).decode())
                     .replace("__W__", str(width_px)).replace("__H__", str(height_px)))
    return page


