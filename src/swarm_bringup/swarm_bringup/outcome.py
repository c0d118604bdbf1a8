"""The mission's outcome from the UAVs' states, without ROS: which targets were reached, by
which sub-swarm's UAVs and when, how many UAVs came home and how many were lost. The
recorder runs it live and latches /mission/result (also into the bag); the report reads
that result, or runs it on the states of a bag recorded without one.

A target counts as reached when a UAV of the sub-swarm whose route serves it passes within
the mission's target_radius_m horizontally (its centre lane flies over the target). States
of a rolled-back epoch are superseded by the later epoch's state of the same tick."""
import math
from dataclasses import asdict, dataclass

from uav_agent.targets import TARGET_RADIUS_M, horizontal_miss, reached

MODE_FINISHED = 4               # UavState.MODE_FINISHED
LOSS_CAUSES = ("host", "threat", "event", "timeout")   # by UavLost.CAUSE_HOST, _THREAT, _EVENT, _TIMEOUT
NO_SUBSWARM = 4294967295        # a target no plan gave a sub-swarm (dropped before any served it)


@dataclass
class TargetOutcome:
    target_id: int
    subswarm_id: int
    reached: bool
    first_s: float              # sim time the first of its UAVs passed within the radius (nan: none)
    last_s: float               # sim time the last of them did (nan: none)
    uavs: int                   # how many of its UAVs passed within the radius
    closest_m: float            # closest horizontal pass of any of its UAVs (inf: none seen)
    dropped: str = ""           # why a plan revision dropped it (capacity, endurance, ...)


class Accounting:
    def __init__(self, routes, radius_m=TARGET_RADIUS_M):
        """routes: [(subswarm_id, [(target_id, x, y), ...]), ...], the plan's routes."""
        self.radius = float(radius_m)
        # passes this near are kept tick by tick, so that a later epoch's state replaces them
        self.near = max(5.0 * self.radius, 1000.0)
        self.served_by = {}                     # subswarm -> [(target, x, y, from tick)]
        self.closest = {}
        self.subswarm_of_target = {}
        self.dropped = {}                       # target -> why the latest revision dropped it
        self.revise(0, routes)
        self.passes = {}                        # (target, uav) -> {tick: (epoch, distance)}, within near
        self.last = {}                          # uav -> (tick, epoch, mode)
        self.lost = {}                          # uav -> cause (LOSS_CAUSES)

    def revise(self, tick, routes, dropped=None):
        """A plan revision in force from `tick` (routes as plan_routes gives them): a target a
        sub-swarm newly serves counts its passes from that tick on; `dropped` (target -> why)
        replaces the previous revision's."""
        for subswarm, targets in routes:
            for target, x, y in targets:
                served = self.served_by.setdefault(int(subswarm), [])
                if all(t != int(target) for t, *_ in served):
                    served.append((int(target), float(x), float(y), int(tick)))
                self.subswarm_of_target[int(target)] = int(subswarm)
                self.closest.setdefault(int(target), math.inf)
        if dropped is not None:
            self.dropped = {int(t): str(why) for t, why in dropped.items()}
            for t in self.dropped:
                self.closest.setdefault(t, math.inf)

    def observe(self, uav, subswarm, tick, epoch, x, y, mode):
        latest = self.last.get(uav)
        if latest is None or (tick, epoch) >= latest[:2]:
            self.last[uav] = (tick, epoch, mode)
        for target, tx, ty, since in self.served_by.get(int(subswarm), ()):
            if tick < since:
                continue
            d = float(horizontal_miss(x, y, tx, ty))
            self.closest[target] = min(self.closest[target], d)
            seen = self.passes.get((target, uav))
            if d > self.near and (seen is None or tick not in seen):
                continue
            seen = self.passes.setdefault((target, uav), {})
            if tick not in seen or epoch >= seen[tick][0]:
                seen[tick] = (epoch, d)

    def declare_lost(self, uav, cause=0):
        """cause: a UavLost.CAUSE_* code (the first declaration of a UAV counts)."""
        self.lost.setdefault(int(uav), LOSS_CAUSES[cause] if 0 <= cause < len(LOSS_CAUSES) else "host")

    def targets(self, step_s):
        out = []
        for target in sorted(set(self.subswarm_of_target) | set(self.dropped)):
            firsts = []                          # each UAV's first tick within the radius
            near = []
            for (t, _uav), seen in self.passes.items():
                if t != target:
                    continue
                near += [d for _, d in seen.values()]
                inside = [tick for tick, (_, d) in seen.items() if reached(d, self.radius)]
                if inside:
                    firsts.append(min(inside))
            # closest of the final states where any came near, else of every state (farther)
            closest = min(near) if near else self.closest[target]
            out.append(TargetOutcome(target, self.subswarm_of_target.get(target, NO_SUBSWARM), bool(firsts),
                                     min(firsts) * step_s if firsts else math.nan,
                                     max(firsts) * step_s if firsts else math.nan,
                                     len(firsts), closest, "" if firsts else self.dropped.get(target, "")))
        return out

    def result(self, step_s, tot_targets=(), tot_time_s=math.nan, aborted=""):
        """The outcome as a plain dict (the fields of MissionResult); step_s: s per tick;
        tot_*: the plan's time on target, whose spread and error the result gives; aborted:
        why the mission stopped before the clock's end ("" when it did not)."""
        targets = self.targets(step_s)
        firsts = [t.first_s for t in targets if t.target_id in set(tot_targets)]
        spread = max(firsts) - min(firsts) if firsts else math.nan
        error = max(abs(f - tot_time_s) for f in firsts) if firsts and not math.isnan(tot_time_s) else math.nan
        home = sum(1 for uav, (_, _, mode) in self.last.items() if mode == MODE_FINISHED and uav not in self.lost)
        reached = sum(t.reached for t in targets)
        return dict(target_radius_m=self.radius, all_targets_reached=reached == len(targets),
                    tot_arrival_spread_s=spread, tot_arrival_error_s=error,
                    targets_total=len(targets), targets_reached=reached, uavs_total=len(self.last),
                    uavs_home=home, uavs_lost=len(self.lost), lost_uav_ids=sorted(self.lost),
                    **{f"uavs_lost_{cause}": sum(c == cause for c in self.lost.values()) for cause in LOSS_CAUSES},
                    targets=[asdict(t) for t in targets], aborted=str(aborted))


def result_of_states(plan, revisions, states, losses, step_s) -> dict:
    """The outcome of a flight from its plan (a MissionPlan), its revisions, its states
    (records with uav, subswarm, tick, epoch, x, y, mode: one per UAV and tick, the latest
    epoch's) and its losses (UavLost): the recorder's rule, for a bag recorded without a result."""
    accounting = Accounting(plan_routes(plan), plan.target_radius_m)
    for revision in revisions:
        accounting.revise(*revision_of_plan(revision))
    for rec in sorted(states, key=lambda r: (r.uav, r.tick)):
        accounting.observe(rec.uav, rec.subswarm, rec.tick, rec.epoch, rec.x, rec.y, rec.mode)
    for lost in losses:
        accounting.declare_lost(lost.uav_id, lost.cause)
    return accounting.result(step_s, tuple(plan.tot_targets), plan.tot_time_s)


def plan_routes(plan):
    """Accounting's routes from a MissionPlan message."""
    return [(r.subswarm_id, [(t, plan.targets[t].x, plan.targets[t].y) for t in r.target_ids]) for r in plan.routes]


def revision_of_plan(plan):
    """Accounting.revise's (tick, routes, dropped) of a MissionPlan on /mission/revisions."""
    return (int(plan.in_force_tick), plan_routes(plan),
            {int(t): why for t, why in zip(plan.dropped_targets, plan.dropped_reasons)})


def _ranges(ids) -> str:
    """UAV ids as runs: [10, 11, 12, 15] -> 'UAVs 10-12, 15'."""
    runs, ids = [], sorted(ids)
    for uav in ids:
        if runs and uav == runs[-1][1] + 1:
            runs[-1][1] = uav
        else:
            runs.append([uav, uav])
    return "UAVs " + ", ".join(f"{a}-{b}" if b > a else f"{a}" for a, b in runs)


def _causes(result) -> str:
    """'; host 40, threat 5' when the losses have more than one cause or one other than a host."""
    counts = [(c, result.get(f"uavs_lost_{c}", 0)) for c in LOSS_CAUSES]
    counts = [(c, n) for c, n in counts if n]
    if not counts or [c for c, _ in counts] == ["host"]:
        return ""
    return "; " + ", ".join(f"{c} {n}" for c, n in counts)


def succeeded(result) -> bool:
    """The mission did its job: flown to its end, every target reached and no UAV lost."""
    return bool(result["all_targets_reached"] and not result["uavs_lost"] and not result.get("aborted"))


def result_line(result) -> str:
    """One line a planner reads first: did the mission do its job."""
    verdict = "SUCCESS" if succeeded(result) else "INCOMPLETE" + (
        f" (stopped early: {result['aborted']})" if result.get("aborted") else "")
    missed = [t["target_id"] for t in result["targets"] if not t["reached"] and not t.get("dropped")]
    dropped = {}
    for t in result["targets"]:
        if not t["reached"] and t.get("dropped"):
            dropped.setdefault(t["dropped"], []).append(t["target_id"])
    return (f"{verdict}: {result['targets_reached']}/{result['targets_total']} targets reached"
            + (f" (not reached: {missed})" if missed else "")
            + "".join(f"; dropped for {why}: {ids}" for why, ids in sorted(dropped.items()))
            + f", {result['uavs_home']}/{result['uavs_total']} UAVs home, {result['uavs_lost']} lost"
            + (f" ({_ranges(result['lost_uav_ids'])}{_causes(result)})" if result.get("lost_uav_ids") else "")
            + (f"; time on target: first arrivals within {result['tot_arrival_spread_s']:.1f} s of each other"
               if math.isfinite(result.get("tot_arrival_spread_s", math.nan)) else "")
            + (f", {result['tot_arrival_error_s']:.1f} s from the set time"
               if math.isfinite(result.get("tot_arrival_error_s", math.nan)) else ""))
