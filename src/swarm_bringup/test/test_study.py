"""Studies: the study file checked, draws seeded by the draw id alone, the statistics, and a
study of 20 draws on a local Dask cluster with one worker SIGKILLed in the middle (no draw
lost, none twice, each row the batch engine's flight of its draw), then resumed."""
import math
import os
import signal
import textwrap

import pyarrow.parquet as pq
import pytest
import yaml

from router.mission import load_mission_doc
from swarm_bringup.adaptive import fly, load_inputs
from swarm_bringup.study.draws import draw_of, drawn_doc, point_doc
from swarm_bringup.study.spec import StudyError, load_study
from swarm_bringup.study.stats import mean_interval, wilson

MISSION = {
    "name": "study_short", "depot": {"x": 6000.0, "y": 5000.0},
    "targets": [{"x": 9000.0, "y": 8000.0}, {"x": 4000.0, "y": 8500.0}, {"x": 9500.0, "y": 4000.0},
                {"x": 3000.0, "y": 4000.0}],
    "vehicles": {"capacity": 2}, "subswarm_uavs": [6, 4, 4],
    "weights": {"alpha": 1.0, "beta": 1.0, "delta": 1000.0, "lambda_kill": 3000.0, "omega": 1.0},
    "router": {"population": 6, "generations": 3, "seed": 1},
    "simulation": {"schedule": "warp", "duration_s": 1200.0, "formation": {"swarmHeight": 1}},
}
STUDY = """
name: short_odds
missions:
  - {mission: mission.yaml}
draws: 10
policies: [adaptive, frozen]
draw:
  attrition: true
  lose_subswarm: {probability: 0.5, at_s: [60, 300]}
"""


def write_study(tmp_path, text=STUDY, mission=MISSION):
    (tmp_path / "mission.yaml").write_text(yaml.safe_dump(mission))
    (tmp_path / "study.yaml").write_text(textwrap.dedent(text))
    return str(tmp_path / "study.yaml")


@pytest.mark.parametrize("change, named", [
    ("draws: 0", "draws: expected an integer >= 1"),
    ("policies: [adaptive, bold]", "policies: expected a list of"),
    ("wind: 3", "wind: unknown entry"),
    ("draw: {attrition: yes please}", "draw.attrition: expected true or false"),
    ("draw: {lose_subswarm: {probability: 1.5, at_s: [60, 300]}}", "draw.lose_subswarm.probability"),
    ("draw: {lose_subswarm: {probability: 0.5, at_s: [300, 60]}}", "draw.lose_subswarm.at_s"),
    ("sweep: {vehicles.capacity: []}", "sweep.vehicles.capacity: expected a list"),
    ("missions: [{mission: elsewhere.yaml}]", "missions[0].mission: elsewhere.yaml: no such file"),
])
def test_a_bad_study_file_is_refused_with_the_entry_named(tmp_path, change, named):
    doc = {**yaml.safe_load(STUDY), **yaml.safe_load(change)}
    path = write_study(tmp_path, yaml.safe_dump(doc))
    with pytest.raises(StudyError, match="study .*study.yaml: " + named.replace("[", r"\[").replace("]", r"\]")
                       .replace(".", r"\.")):
        load_study(path)


def test_a_sweep_range_and_lists_give_every_point(tmp_path):
    study = load_study(write_study(tmp_path, STUDY + "sweep:\n  vehicles.capacity: {from: 2, to: 4, step: 1}\n"
                                   "  simulation.formation.percentPath: [0.2, 0.4]\n"))
    points = study.points()
    assert len(points) == 6 and {"vehicles.capacity": 4, "simulation.formation.percentPath": 0.4} in points
    doc = point_doc(load_mission_doc(study.missions[0].path), points[-1])
    assert doc["vehicles"]["capacity"] == 4 and doc["simulation"]["formation"]["percentPath"] == 0.4
    assert doc["simulation"]["formation"]["swarmHeight"] == 1


def test_draw_k_is_the_same_whatever_else_and_the_loss_follows_its_odds(tmp_path):
    study = load_study(write_study(tmp_path))
    assert draw_of(study, 7, 3) == draw_of(study, 7, 3)
    draws = [draw_of(study, k, 3) for k in range(400)]
    assert len({d.seed for d in draws}) == 400
    lost = [d for d in draws if d.lose_subswarm >= 0]
    assert 0.4 < len(lost) / 400 < 0.6
    assert all(60 <= d.lose_at_s <= 300 and 0 <= d.lose_subswarm < 3 for d in lost)
    assert {d.lose_subswarm for d in lost} == {0, 1, 2}
    doc = drawn_doc(MISSION, lost[0], study.draw, "frozen")
    assert doc["adaptive"] == {"seed": lost[0].seed, "attrition": True, "replan": False}
    assert doc["events"] == [{"kind": "lose_subswarm", "subswarm": lost[0].lose_subswarm, "at_s": lost[0].lose_at_s}]
    assert "events" not in MISSION


def test_wilson_interval_and_mean_interval():
    low, high = wilson(8, 10)                       # the textbook example: 0.490 .. 0.943
    assert math.isclose(low, 0.4902, abs_tol=1e-4) and math.isclose(high, 0.9433, abs_tol=1e-4)
    assert wilson(0, 10)[0] == 0.0 and math.isclose(wilson(10, 10)[1], 1.0)
    wide, narrow = wilson(50, 100), wilson(5000, 10000)
    assert math.isclose((wide[1] - wide[0]) / (narrow[1] - narrow[0]), 10.0, rel_tol=0.02)   # 1/sqrt(n)
    mean, lo, hi = mean_interval([1.0, 2.0, 3.0])
    assert mean == 2.0 and math.isclose(hi - mean, 1.959964 * 1.0 / math.sqrt(3), rel_tol=1e-5) and lo < mean




def test_a_study_on_a_local_cluster_survives_a_killed_worker_and_resumes(tmp_path, terrain):
    from swarm_bringup.study.engine import TABLE, connect, run
    from swarm_bringup.study.report import write_report
    study = load_study(write_study(tmp_path))
    out = str(tmp_path / "results")
    client, cluster = connect(workers=2)
    killed = []

    def kill_a_worker(done, total, client):
        if done == 5 and not killed:          # on progress: a quarter of the draws in
            pids = client.run(os.getpid)
            killed.append(sorted(pids.values())[0])
            os.kill(killed[0], signal.SIGKILL)
    try:
        run(study, out, client, on_progress=kill_a_worker, configs=dict(terrain=terrain), say=lambda _: None)
    finally:
        client.close()
        cluster.close()
    assert killed
    rows = pq.read_table(os.path.join(out, TABLE)).to_pylist()
    assert len(rows) == 20 and len({r["draw_id"] for r in rows}) == 20
    assert {(r["policy"], r["draw"]) for r in rows} == {(p, k) for p in ("adaptive", "frozen") for k in range(10)}
    # a row is the batch engine's flight of its draw, flown here without Dask
    row = next(r for r in rows if r["policy"] == "adaptive" and r["lose_subswarm"] >= 0)
    path = os.path.join(out, "missions", "mission.yaml")
    doc = drawn_doc(load_mission_doc(path), draw_of(study, row["draw"], 3), study.draw, "adaptive")
    (tmp_path / "draw.yaml").write_text(yaml.safe_dump(doc))
    alone = fly(load_inputs(str(tmp_path / "draw.yaml"), terrain, formation_overrides={"swarmHeight": 1}), "adaptive")
    assert (alone.value_served, sum(alone.lost.values()), len(alone.revisions)) == \
        (row["value_served"], row["uavs_lost"], row["revisions"])
    summary = write_report(study, rows, str(tmp_path / "report.html"))
    assert {s["policy"]: s["draws"] for s in summary} == {"adaptive": 10, "frozen": 10}
    assert all(s["success_low"] <= s["success"] <= s["success_high"] for s in summary)
    # started again: every draw is in the table, none flown again
    client, cluster = connect(workers=1)
    try:
        again = run(study, out, client, configs=dict(terrain=terrain), say=lambda _: None,
                    on_progress=lambda *a: pytest.fail("a draw already in the table was flown again"))
    finally:
        client.close()
        cluster.close()
    assert sorted(again.rows) == sorted(r["draw_id"] for r in rows)


def test_the_command_refuses_a_bad_study_file_in_one_line_and_writes_a_draws_mission(tmp_path):
    import subprocess

    from router.mission import load_mission
    from swarm_processes import executable
    bad = write_study(tmp_path, STUDY.replace("draws: 10", "draws: -1"))
    out = subprocess.run([executable("swarm_bringup", "study"), bad], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and out.stderr.strip().count("\n") == 0, out.stderr
    assert out.stderr.startswith("study: error: study ") and "draws: expected an integer >= 1" in out.stderr
    good = write_study(tmp_path)
    study = load_study(good)
    out = subprocess.run([executable("swarm_bringup", "study"), good, "--out", str(tmp_path / "r"),
                          "--draw-mission", "mission|frozen||3"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    path = out.stdout.split("mission ", 1)[1].splitlines()[0].strip()
    mission = load_mission(path)
    draw = draw_of(study, 3, 3)
    assert mission.adaptive.seed == draw.seed and mission.adaptive.attrition and not mission.adaptive.replan
    assert "make mission MISSION=" in out.stdout
    # a scheduler nobody runs: one line, no traceback
    out = subprocess.run([executable("swarm_bringup", "study"), good, "--out", str(tmp_path / "r"),
                          "--scheduler", "tcp://127.0.0.1:9"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 1 and out.stderr.strip().count("\n") == 0, out.stderr
    assert out.stderr.startswith("study: error: --scheduler tcp://127.0.0.1:9: no Dask scheduler answers there")
    # a mission that cannot be flown (a target off the map): one line naming it
    off = write_study(tmp_path, STUDY, dict(MISSION, targets=MISSION["targets"] + [{"x": 1e7, "y": 1e7}]))
    out = subprocess.run([executable("swarm_bringup", "study"), off, "--out", str(tmp_path / "off"), "--workers", "1"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 1 and out.stderr.strip().count("\n") == 0, out.stderr
    assert "targets[4]" in out.stderr and "outside the map" in out.stderr, out.stderr


def test_targets_of_opportunity_are_drawn_within_the_search_areas(tmp_path):
    import math

    from router.mission import load_mission
    mission = dict(MISSION, search_areas=[{"x": 5000.0, "y": 9000.0, "radius_m": 800.0},
                                          {"lat": 38.4, "lon": -114.45, "radius_m": 500.0}],
                   adaptive={"sensor_range_m": 2000.0})
    study = load_study(write_study(tmp_path, STUDY.replace("  attrition: true", "  attrition: true\n"
                                                           "  targets_of_opportunity: {count: [1, 3], value: 2}"),
                                   mission))
    draws = [draw_of(study, k, 3) for k in range(200)]
    assert {len(d.opportunities) for d in draws} == {1, 2, 3}
    assert draw_of(study, 5, 3) == draw_of(study, 5, 3)
    placed = [drawn_doc(mission, d, study.draw, "adaptive")["targets"][len(MISSION["targets"]):] for d in draws]
    flat = [t for p in placed for t in p]
    assert all(t["hidden"] and t["value"] == 2.0 for t in flat)
    xy = [t for t in flat if "x" in t]
    assert xy and all(math.hypot(t["x"] - 5000.0, t["y"] - 9000.0) <= 800.0 + 0.1 for t in xy)
    ll = [t for t in flat if "lat" in t]
    assert ll and all(abs(t["lat"] - 38.4) * 111320.0 <= 500.0 + 0.1 for t in ll)
    # a drawn mission (x/y areas only) is one the mission loader accepts, its new targets hidden
    only_xy = dict(mission, search_areas=mission["search_areas"][:1])
    doc = drawn_doc(only_xy, draws[0], study.draw, "adaptive")
    (tmp_path / "drawn.yaml").write_text(yaml.safe_dump(doc))
    loaded = load_mission(str(tmp_path / "drawn.yaml"))
    assert loaded.hidden.sum() == len(draws[0].opportunities) and not loaded.hidden[:len(MISSION["targets"])].any()
