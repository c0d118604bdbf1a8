"""The `plan` command: JSON out, a PNG of route and front, and clear errors."""
import json
import os
import subprocess
import textwrap

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
PLAN = os.path.join(ROOT, "install", "path_planner", "lib", "path_planner", "plan")
CONFIG = """
terrain_server:
  ros__parameters:
    terrain_source: synthetic
    cell_size: 750.0
    synthetic_rows: 40
    synthetic_cols: 40
    threats_file: {threats}
    hideability_radius: 2250.0
    layer_cache_dir: {cache}
"""
THREATS = ("threats:\n  - {name: r1, x: 15000.0, y: 15000.0, antenna_height: 10.0, detect_radius: 6000.0, "
           "kill_radius: 3000.0, lethality: 0.5}\n")


def run(tmp_path, *args):
    (tmp_path / "threats.yaml").write_text(THREATS)
    (tmp_path / "terrain.yaml").write_text(textwrap.dedent(CONFIG.format(threats=tmp_path / "threats.yaml",
                                                                          cache=tmp_path / "cache")))
    return subprocess.run([PLAN, "--terrain-config", str(tmp_path / "terrain.yaml"),
                           "--planner-config", os.path.join(ROOT, "config/planner.yaml"), *args],
                          capture_output=True, text=True, timeout=600)


def test_plan_prints_json_and_draws_the_figure(tmp_path):
    png = tmp_path / "plan.png"
    out = run(tmp_path, "--start", "2000", "2000", "--mid", "15000", "25000", "--end", "28000", "3000",
              "--png", str(png))
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    assert set(doc) >= {"waypoints", "measures", "pareto", "cost", "risk", "full_cost", "half_cost"}
    assert len(doc["waypoints"]) >= 3 and len(doc["pareto"]) >= 1
    assert set(doc["measures"]) == {"path", "climb", "detect", "kill", "terrain"}
    assert png.stat().st_size > 20000


def test_plan_with_a_point_off_the_map_says_so(tmp_path):
    out = run(tmp_path, "--start", "2000", "2000", "--mid", "15000", "99000", "--end", "28000", "3000")
    assert out.returncode == 2
    assert "off the map" in out.stderr and "Traceback" not in out.stderr
