"""Triplet costs for routes (thesis 4.2.5), their cache, and route waypoints.

A route depot, n1 .. nk, depot is flown as the overlapping triplets (depot, n1, n2),
(n1, n2, n3) ... (n(k-1), nk, depot); the first is charged its full cost, every later one
its half cost (mid to end), since consecutive triplets overlap from the first's mid on. A
one-target route is the triplet (depot, n1, depot)."""
import hashlib
import json
import os


def route_triplets(route):
    """Triplet keys (node ids, depot = 0) of one route, in flying order."""
    nodes = [0] + [int(c) for c in route] + [0]
    if len(route) == 1:
        return [(0, nodes[1], 0)]
    return [tuple(nodes[i:i + 3]) for i in range(len(nodes) - 2)]


class TripletCache:
    """Costs and chosen paths of solved triplets, persisted as JSON keyed by the hash of
    everything that determines them (terrain layers, weights, planner settings)."""

    def __init__(self, directory, key_material):
        self.key = hashlib.sha256(json.dumps(key_material, sort_keys=True).encode()).hexdigest()[:20]
        self.path = os.path.join(directory, f"triplets_{self.key}.json") if directory else None
        self.entries = {}
        self.hits = self.lookups = 0
        if self.path and os.path.isfile(self.path):
            with open(self.path) as handle:
                self.entries = {tuple(json.loads(k)): v for k, v in json.load(handle).items()}

    def __contains__(self, key):
        return key in self.entries

    def get(self, key):
        return self.entries.get(key)

    def put(self, key, full_cost, half_cost, waypoints, mid_index, cost, risk, half_risk, front=()):
        """front: (cost, risk) of every path of the planner's archive (the report draws it)."""
        self.entries[key] = dict(full=full_cost, half=half_cost, waypoints=waypoints, mid=mid_index,
                                 cost=cost, risk=risk, half_risk=half_risk, front=[list(p) for p in front])

    def save(self):
        if not self.path:
            return
        os.makedirs(os.path.dirname(self.path), exist_ok=True)
        tmp = self.path + ".tmp"
        with open(tmp, "w") as handle:
            json.dump({json.dumps(list(k)): v for k, v in self.entries.items()}, handle)
        os.replace(tmp, self.path)   # atomic: a crash never leaves half a cache

    @property
    def hit_rate(self):
        return self.hits / self.lookups if self.lookups else 0.0


def missing(routes_list, cache):
    """Every triplet of every route of every solution not yet in the cache, each once. The
    batch's unique triplets are its cache lookups, a hit if already there: a triplet two
    solutions (or one twice) need is one purchase, not a hit."""
    wanted = list(dict.fromkeys(key for routes in routes_list for r in routes for key in route_triplets(r)))
    out = [key for key in wanted if key not in cache]
    cache.lookups += len(wanted)
    cache.hits += len(wanted) - len(out)
    return out


def _overlap_sum(routes, cache, whole, half):
    """The 4.2.5 rule: each route's first triplet counted whole, every later one from its mid."""
    total = 0.0
    for r in routes:
        keys = route_triplets(r)
        total += cache.get(keys[0])[whole]
        for key in keys[1:]:
            total += cache.get(key)[half]
    return total


def routes_cost(routes, cache):
    """Weighted cost + risk (the router's objective): full first triplet, then half costs."""
    return _overlap_sum(routes, cache, "full", "half")


def routes_risk(routes, cache):
    """Risk objective (eq. 3.2) by the same rule: the first triplet's risk, then each later
    triplet's risk from its mid on."""
    return _overlap_sum(routes, cache, "risk", "half_risk")


def route_waypoints(route, cache, points=None):
    """Concatenated waypoints (4.2.5): the first triplet's whole path, then the part of each
    later triplet after its mid. The heading change where two parts join is not bounded by
    this rule; the swarm's turn-rate limit flies it. Returns (waypoints, where) with
    where[i] the index of the route's i-th target among the waypoints, by construction (the
    first triplet's mid and end, then the end of each later part but the last). The planner's
    waypoints are cell centres; with `points` (node id -> (x, y)) each target's waypoint is
    moved onto the target itself, so that the centre lane flies over it."""
    keys = route_triplets(route)
    first = cache.entries[keys[0]]
    waypoints = [tuple(p) for p in first["waypoints"]]
    where = [first["mid"]] + ([len(waypoints) - 1] if len(route) > 1 else [])
    for key in keys[1:]:
        entry = cache.entries[key]
        waypoints += [tuple(p) for p in entry["waypoints"][entry["mid"] + 1:]]
        where.append(len(waypoints) - 1)
    where = where[: len(route)]
    if points is not None:
        for target, k in zip(route, where):
            waypoints[k] = (float(points[target][0]), float(points[target][1])) + tuple(waypoints[k][2:])
    return waypoints, where
