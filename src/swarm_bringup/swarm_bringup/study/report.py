"""The study's report (report.html beside draws.parquet): per mission x policy x sweep point
the value served (its ECDF, the mean and its 95 % interval), the probability of success
(every target reached) with its Wilson 95 % interval, and each swept parameter's effect."""
import base64
import html
import io
import json
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .stats import ecdf, mean_interval, wilson  # noqa: E402


def summarise(rows) -> list:
    """One dict per (mission, policy, point): draws, value mean and interval, success and its
    Wilson interval, UAVs lost, flight and wall time."""
    groups = defaultdict(list)
    for r in rows:
        groups[(r["mission"], r["policy"], r["point"])].append(r)
    out = []
    for (mission, policy, point), rs in sorted(groups.items()):
        n = len(rs)
        wins = sum(1 for r in rs if r["success"])
        mean, low, high = mean_interval([r["value_served"] for r in rs])
        p_low, p_high = wilson(wins, n)
        out.append(dict(mission=mission, policy=policy, point=point, draws=n, value_mean=mean, value_low=low,
                        value_high=high, value_total=rs[0]["value_total"], success=wins / n, success_low=p_low,
                        success_high=p_high, uavs_lost_mean=sum(r["uavs_lost"] for r in rs) / n,
                        flight_s_mean=sum(r["flight_s"] for r in rs) / n, wall_s_mean=sum(r["wall_s"] for r in rs) / n))
    return out


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def _label(policy, point):
    return policy + (f" {point}" if point else "")


def ecdf_figure(rows, mission) -> str:
    fig, ax = plt.subplots(figsize=(7, 4))
    series = defaultdict(list)
    for r in rows:
        if r["mission"] == mission:
            series[(r["policy"], r["point"])].append(r["value_served"])
    for (policy, point), values in sorted(series.items()):
        x, f = ecdf(values)
        ax.step(x, f, where="post", label=_label(policy, point))
    ax.set_xlabel("value served")
    ax.set_ylabel("fraction of draws at most")
    ax.set_title(f"{mission}: value served, ECDF")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _png(fig)


def sweep_figure(summary, mission, key) -> str:
    """The mean value served (95 % interval) against one swept key, a line per policy (the
    other keys' points apart)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    lines = defaultdict(list)
    for s in summary:
        if s["mission"] != mission or not s["point"]:
            continue
        point = json.loads(s["point"])
        rest = {k: v for k, v in point.items() if k != key}
        lines[(s["policy"], json.dumps(rest, sort_keys=True) if rest else "")].append((point[key], s))
    for (policy, rest), pts in sorted(lines.items()):
        pts.sort(key=lambda p: p[0])
        x = [p for p, _ in pts]
        y = [s["value_mean"] for _, s in pts]
        err = [[s["value_mean"] - s["value_low"] for _, s in pts], [s["value_high"] - s["value_mean"] for _, s in pts]]
        ax.errorbar(x, y, yerr=err, marker="o", capsize=3, label=_label(policy, rest))
    ax.set_xlabel(key)
    ax.set_ylabel("mean value served (95 % interval)")
    ax.set_title(f"{mission}: the effect of {key}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _png(fig)


def write_report(study, rows, path):
    summary = summarise(rows)
    cells = "".join(
        f"<tr><td>{html.escape(s['mission'])}</td><td>{s['policy']}</td><td>{html.escape(s['point'])}</td>"
        f"<td>{s['draws']}</td><td>{s['value_mean']:.2f} [{s['value_low']:.2f}, {s['value_high']:.2f}] "
        f"of {s['value_total']:g}</td><td>{s['success']:.3f} [{s['success_low']:.3f}, {s['success_high']:.3f}]</td>"
        f"<td>{s['uavs_lost_mean']:.2f}</td><td>{s['flight_s_mean']:.0f}</td><td>{s['wall_s_mean']:.2f}</td></tr>"
        for s in summary)
    figures = []
    for m in sorted({r["mission"] for r in rows}):
        figures.append(f'<h2>{html.escape(m)}</h2><img src="data:image/png;base64,{ecdf_figure(rows, m)}">')
        for key in study.sweep:
            figures.append(f'<img src="data:image/png;base64,{sweep_figure(summary, m, key)}">')
    page = f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>study {html.escape(study.name)}</title>
<style>body{{font-family:sans-serif;margin:2em}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:4px 8px;text-align:right}} td:first-child,th:first-child{{text-align:left}}</style>
</head><body><h1>Study {html.escape(study.name)}</h1>
<p>{len(rows)} draws: {study.draws} per mission x policy x sweep point, seed {study.seed}; the value served on
the flown track, success = every target reached; intervals are 95 % (the mean's normal interval, the
success probability's Wilson score interval).</p>
<table><tr><th>mission</th><th>policy</th><th>point</th><th>draws</th><th>value served, mean [95 %]</th>
<th>P(success) [Wilson 95 %]</th><th>UAVs lost, mean</th><th>flight s, mean</th><th>wall s a draw</th></tr>
{cells}</table>{''.join(figures)}</body></html>"""
    with open(path, "w") as handle:
        handle.write(page)
    return summary
