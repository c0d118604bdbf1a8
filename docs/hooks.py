"""mkdocs hook: the reference pages generated from the code before each build, so that they
cannot drift from it: every mission field and its default (router.mission's dataclasses),
every node's parameters (the tables the nodes declare), every command's options (its
argparse --help)."""
import os
import subprocess

COMMANDS = [("swarm_bringup", "mission"), ("swarm_bringup", "study"), ("swarm_bringup", "report"),
            ("swarm_bringup", "export"), ("swarm_bringup", "play"), ("swarm_bringup", "reindex"),
            ("swarm_bringup", "keystore"), ("path_planner", "plan"), ("router", "solve"),
            ("terrain_server", "terrain_summary")]


def node_tables() -> dict:
    """node executable -> {parameter: (default, description)}, the tables the nodes declare."""
    from dataclasses import fields

    from path_planner.config import PARAMETERS as PLANNER
    from router.mission import RouterSettings
    from router.pool import PoolSettings
    from router.router_node import RouterNodeSettings
    from router.world_node import WorldNodeSettings
    from sim_clock.clock_node import PARAMETERS as CLOCK
    from swarm_bringup.recorder import RecorderSettings
    from swarm_contracts.parameters import table
    from terrain_server.server_node import PARAMETERS as TERRAIN
    from uav_agent.agent_node import FORMATION_FIELDS, HOST_PARAMETERS
    router = {**table(RouterNodeSettings), **table(PoolSettings),
              **{f"router.{f.name}": ("(the mission's)", f"overrides the mission's router.{f.name} "
                                      f"(default {f.default!r})") for f in fields(RouterSettings)}}
    formation = {name: (f.default, "formation parameter (config/formation.yaml)") for name, f in FORMATION_FIELDS.items()}
    return {"terrain_server/terrain_server": TERRAIN, "path_planner/planner": PLANNER, "router/router": router,
            "router/world": table(WorldNodeSettings), "sim_clock/sim_clock": CLOCK,
            "uav_agent/agent_host": {**HOST_PARAMETERS, **formation},
            "swarm_bringup/recorder": table(RecorderSettings)}


def _cell(value) -> str:
    return str(value).replace("|", "\\|").replace("\n", " ")


def mission_page() -> str:
    from router.mission import REQUIRED, SECTIONS, mission_defaults
    rows = "\n".join(f"| `{key}` | `{_cell(repr(value))}` |" for key, value in sorted(mission_defaults().items()))
    return ("# Mission file reference\n\nGenerated from `router/mission.py` (the one home of every "
            "field's default). Required: " + ", ".join(f"`{k}`" for k in REQUIRED) + ". Sections: " +
            ", ".join(f"`{k}`" for k in SECTIONS) + ".\n\n| field | default |\n|---|---|\n" + rows + "\n")


def nodes_page() -> str:
    out = ["# Node parameters\n\nGenerated from the tables each node declares (with their "
           "descriptions, as `ros2 param describe` shows them).\n"]
    for node, params in node_tables().items():
        out.append(f"\n## `ros2 run {node.replace('/', ' ')}`\n\n| parameter | default | description |\n|---|---|---|")
        out += [f"| `{name}` | `{_cell(repr(default))}` | {_cell(text)} |" for name, (default, text) in params.items()]
    return "\n".join(out) + "\n"


def commands_page() -> str:
    from swarm_processes import executable
    out = ["# Commands\n\nGenerated from each command's `--help` (`ros2 run PACKAGE COMMAND --help`).\n"]
    for package, name in COMMANDS:
        text = subprocess.run([executable(package, name), "--help"], capture_output=True, text=True, timeout=60,
                              env=dict(os.environ, COLUMNS="100")).stdout.strip()
        if not text:
            raise RuntimeError(f"{package} {name} --help printed nothing")
        out.append(f"\n## `ros2 run {package} {name}`\n\n```\n{text}\n```")
    return "\n".join(out) + "\n"


def on_pre_build(config, **kwargs):
    folder = os.path.join(config["docs_dir"], "reference")
    os.makedirs(folder, exist_ok=True)
    for name, page in (("mission.md", mission_page), ("nodes.md", nodes_page), ("commands.md", commands_page)):
        with open(os.path.join(folder, name), "w") as handle:
            handle.write(page())
