"""The one colour rule of a sub-swarm, wherever it is drawn: the recorder's markers, the
report's plots and animation, the Foxglove layout's Map panel. Matplotlib's tab10 (the
palette a reader of the plots knows), repeated after ten. ROS-free."""

TAB10 = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
         "#bcbd22", "#17becf")
TARGET = "#ffd700"          # targets (gold)


def subswarm_hex(k: int) -> str:
    """'#rrggbb' of sub-swarm k."""
    return TAB10[int(k) % len(TAB10)]


def subswarm_rgb(k: int) -> tuple:
    """(r, g, b) in [0, 1] of sub-swarm k."""
    h = subswarm_hex(k)
    return tuple(int(h[i:i + 2], 16) / 255.0 for i in (1, 3, 5))
