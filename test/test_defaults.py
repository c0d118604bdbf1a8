"""Every default once: the parameter tables of every node and the mission loader's defaults,
collected, have one default per name (a mission's `simulation.*` and `weights.*` fields are
the clock's and the planner's parameters of the same name), and config/formation.yaml spells
out the formation's defaults, so that the file a user reads cannot drift from the code."""
import os

import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
# mission sections whose fields are node parameters of the same name
SHARED_SECTIONS = ("simulation.", "weights.")


def tables() -> dict:
    """table -> {name: default} of every node and of the mission loader."""
    from path_planner.config import PARAMETERS as planner
    from router.mission import mission_defaults
    from router.router_node import PARAMETERS as router
    from sim_clock.clock_node import PARAMETERS as clock
    from swarm_bringup.recorder import PARAMETERS as recorder
    from terrain_server.server_node import PARAMETERS as terrain
    from uav_agent.agent_node import HOST_PARAMETERS
    from uav_agent.formation import FORMATION_FIELDS

    def plain(table):
        return {name: value[0] for name, value in table.items()}
    mission = {}
    for name, default in mission_defaults().items():
        shared = next((p for p in SHARED_SECTIONS if name.startswith(p)), None)
        mission[name[len(shared):] if shared else f"mission.{name}"] = default
    formation = {name: (list(f.default) if isinstance(f.default, tuple) else f.default)
                 for name, f in FORMATION_FIELDS.items()}
    return {"terrain_server": plain(terrain), "planner": plain(planner), "router": plain(router),
            "sim_clock": plain(clock), "agent_host": {**plain(HOST_PARAMETERS), **formation},
            "recorder": plain(recorder), "mission": mission}


def test_one_default_per_name():
    seen = {}
    for table, values in tables().items():
        for name, default in values.items():
            seen.setdefault(name, {})[table] = default
    clashes = {name: where for name, where in seen.items()
               if len({repr(v) for v in where.values()}) > 1}
    assert not clashes, "names with more than one default: " + "; ".join(
        f"{name}: " + ", ".join(f"{t}={v!r}" for t, v in where.items()) for name, where in sorted(clashes.items()))
    shared = [name for name, where in seen.items() if len(where) > 1]
    assert {"terrain_timeout", "terrain_service", "duration_s", "schedule", "alpha", "uavSpeed"} <= set(shared)


def test_the_formation_file_spells_out_the_formation_defaults():
    from uav_agent.formation import FORMATION_FIELDS
    with open(os.path.join(ROOT, "config", "formation.yaml")) as handle:
        doc = yaml.safe_load(handle)["/**"]["ros__parameters"]
    defaults = {name: (list(f.default) if isinstance(f.default, tuple) else f.default) for name, f in FORMATION_FIELDS.items()}
    assert doc == defaults
