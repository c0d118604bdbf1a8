"""System test: a study's draw flown again through the ROS graph gives its row. The draw
(attrition, and a sub-swarm lost at a drawn time) is flown by the study's worker function
(the batch engine), then written by `study --draw-mission` and flown by the mission launcher
over DDS: the same targets reached and the same UAVs lost, by cause."""
import json
import os
import subprocess
import sys
import textwrap

import yaml
from small_terrain import write_small_terrain

from swarm_bringup.report import read_result
from swarm_bringup.study.draws import draw_id, draw_of
from swarm_bringup.study.engine import prepare
from swarm_bringup.study.flight import fly_draw
from swarm_bringup.study.spec import load_study

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
MISSION = {
    "name": "study_replay", "depot": {"x": 6000.0, "y": 5000.0},
    "targets": [{"x": 9000.0, "y": 8000.0}, {"x": 4000.0, "y": 8500.0}, {"x": 9500.0, "y": 4000.0},
                {"x": 3000.0, "y": 4000.0}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [6, 4, 4],
    "weights": {"alpha": 1.0, "beta": 1.0, "delta": 1000.0, "lambda_kill": 3000.0, "omega": 1.0},
    "router": {"population": 6, "generations": 3, "seed": 1},
    "simulation": {"schedule": "warp", "duration_s": 1200.0, "formation": {"swarmHeight": 1}},
}
STUDY = """
name: replay_odds
missions:
  - {mission: study_replay.yaml}
draws: 4
policies: [adaptive]
draw:
  lose_subswarm: {probability: 1.0, at_s: [100, 250]}
"""


def test_a_draw_flown_again_through_the_graph_gives_its_row(tmp_path):
    write_small_terrain(tmp_path)
    (tmp_path / "study_replay.yaml").write_text(yaml.safe_dump(MISSION))
    (tmp_path / "study.yaml").write_text(textwrap.dedent(STUDY))
    study = load_study(str(tmp_path / "study.yaml"))
    out = tmp_path / "results"
    [(label, point, path, doc, inputs)] = prepare(study, str(out), lambda _: None,
                                                  dict(terrain=str(tmp_path / "terrain.yaml")))
    draw = draw_of(study, 2, len(MISSION["subswarm_uavs"]))
    key = draw_id(label, "adaptive", point, draw.k)
    row = fly_draw(inputs, doc, path, draw, study.draw, "adaptive", dict(draw_id=key))
    assert draw.lose_subswarm >= 0 and row["uavs_lost"] == MISSION["subswarm_uavs"][draw.lose_subswarm]
    written = subprocess.run([sys.executable, "-m", "swarm_bringup.study", str(tmp_path / "study.yaml"),
                              "--out", str(out), "--draw-mission", key], capture_output=True, text=True,
                             timeout=120, cwd=ROOT)
    assert written.returncode == 0, written.stderr
    mission = written.stdout.split("mission ", 1)[1].splitlines()[0].strip()
    bags = tmp_path / "bags"
    flown = subprocess.run([sys.executable, "-m", "swarm_bringup.mission", mission, "--planners", "2", "--hosts", "2",
                            "--terrain-config", str(tmp_path / "terrain.yaml"), "--bags", str(bags),
                            "--log-dir", str(tmp_path / "logs"), "--timeout", "240", "--no-report", "--no-export"],
                           cwd=ROOT, capture_output=True, text=True, timeout=280)
    found = sorted(bags.glob("*_study_replay")) if bags.exists() else []
    assert found, flown.stdout[-3000:] + flown.stderr[-3000:]
    result = read_result(str(found[0]))
    reached = sum(1 for t in result["targets"] if t["reached"])
    assert (reached, result["uavs_lost"]) == (row["targets_reached"], row["uavs_lost"]), (result, row)
    assert result["uavs_lost_event"] == json.loads(row["lost_by_cause"]).get("scripted", 0)
