"""Routes for the swarm: from a YAML file, or the thesis' experiment scenario (6.2.1: a swarm
that splits into sub-swarms of 60, 10, 10, 10 and 10 after take-off, then flies a series of
turns)."""
import math

import numpy as np
import yaml

from .formation import SwarmInputError


def thesis_routes(depot=(0.0, 0.0), heading_deg=90.0, trunk_m=1200.0, leg_m=1500.0, legs=8,
                  spread_deg=(0.0, -50.0, -25.0, 25.0, 50.0), zigzag_deg=22.5):
    """One route per sub-swarm: a common trunk to the split point, then each sub-swarm on its
    own bearing, zigzag_deg either side of it (heading changes of twice that, 45 degrees by
    default: the planner's turn limit) at every leg, and home again."""
    routes = []
    h0 = math.radians(heading_deg)
    split = (depot[0] + trunk_m * math.cos(h0), depot[1] + trunk_m * math.sin(h0))
    for s, spread in enumerate(spread_deg):
        points = [tuple(depot), split]
        bearing = h0 + math.radians(spread)
        x, y = split
        for leg in range(legs):
            turn = math.radians(zigzag_deg) * (1 if (leg + s) % 2 == 0 else -1)
            leg_bearing = bearing + (turn if leg > 0 else 0.0)
            x += leg_m * math.cos(leg_bearing)
            y += leg_m * math.sin(leg_bearing)
            points.append((x, y))
        points.append(tuple(depot))
        routes.append(np.array(points))
    return routes


def load_routes(path: str):
    """routes.yaml: `routes: [{waypoints: [[x, y], ...], num_uavs: n}, ...]` (map frame,
    metres). Returns (routes, sizes or None)."""
    try:
        with open(path) as handle:
            doc = yaml.safe_load(handle) or {}
        entries = doc["routes"]
        routes = [np.asarray(e["waypoints"], dtype=float) for e in entries]
        sizes = [int(e["num_uavs"]) for e in entries] if all("num_uavs" in e for e in entries) else None
    except (OSError, yaml.YAMLError) as exc:
        raise SwarmInputError(f"routes file {path}: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise SwarmInputError(f"routes file {path}: expected `routes:` entries with `waypoints: "
                              f"[[x, y], ...]` and optional `num_uavs` ({exc!r})") from None
    return routes, sizes
