"""`mission --chaos SEED`: faults the launcher injects into its own mission, chosen from the
seed, each on the mission's own progress (never after a wall-clock sleep):
- planner: SIGKILL one planner once it has finished a few jobs (while the router plans:
  the router re-dispatches its goal to the rest of the pool);
- terrain: SIGKILL the terrain server right after and start it again (it loads its layers
  from its cache; the agents fetch the terrain from the new one);
- host: SIGKILL one agent host when the sim clock's tick reaches a chosen tick (the clock
  declares its UAVs lost; the rest fly on; /mission/result names them);
- router: SIGKILL the router when the tick reaches a chosen tick after take-off (a mission
  with adaptive.allocation consensus only: its leads decide in flight with no router; with
  the central router in the loop the mission would stop). Not among the default faults.
The launcher writes what it injected, and when, into stages.json under "chaos"."""
import random
from dataclasses import dataclass, field

FAULTS = ("planner", "terrain", "host", "router")
DEFAULT_FAULTS = ("planner", "terrain", "host")     # router: only where nothing needs it in flight


class ChaosError(ValueError):
    pass


@dataclass
class Chaos:
    planner: int = None            # planner index to kill (None: no planner fault)
    planner_after_jobs: int = 0    # ... once it announces this many solved jobs (PlannerAnnounce.jobs_done)
    restart_terrain: bool = False
    host: int = None               # agent host index to kill (None: no host fault)
    host_at_tick: int = 0          # ... when /swarm/tick reaches this tick
    router_at_tick: int = None     # kill the router when /swarm/tick reaches this tick (None: no router fault)
    injected: list = field(default_factory=list)     # what was done: one dict per fault

    def done(self, fault) -> bool:
        return any(f["fault"] == fault for f in self.injected)


def chaos_plan(seed: int, planners: int, hosts: int, faults=DEFAULT_FAULTS, consensus=False) -> Chaos:
    """The faults of `seed` for a mission with this many planners and agent hosts
    (consensus: its leads decide in flight, with no router)."""
    unknown = set(faults) - set(FAULTS)
    if unknown:
        raise ChaosError(f"--chaos-faults: unknown fault(s) {sorted(unknown)}; choose from {', '.join(FAULTS)}")
    if "planner" in faults and planners < 2:
        raise ChaosError("--chaos planner fault needs --planners 2 or more: killing the only planner leaves no pool")
    if "host" in faults and hosts < 2:
        raise ChaosError("--chaos host fault needs --hosts 2 or more: killing the only host loses every UAV")
    if "router" in faults and not consensus:
        raise ChaosError("--chaos router fault needs a mission with adaptive.allocation: consensus (the central "
                         "router decides in flight: killing it stops the mission)")
    rng = random.Random(seed)
    chaos = Chaos()
    if "planner" in faults:
        chaos.planner, chaos.planner_after_jobs = rng.randrange(planners), rng.randint(1, 3)
    chaos.restart_terrain = "terrain" in faults
    if "host" in faults:
        chaos.host, chaos.host_at_tick = rng.randrange(hosts), rng.randint(60, 240)
    if "router" in faults:
        chaos.router_at_tick = rng.randint(20, 120)
    return chaos
