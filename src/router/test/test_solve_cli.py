import json
import os
import subprocess

from test_gvr import CVRP

SOLVE = os.path.join(os.path.dirname(__file__), "..", "..", "..", "install", "router", "lib", "router", "solve")


def test_solve_prints_one_json_object_with_a_feasible_solution():
    out = subprocess.run([SOLVE, "--instance", str(CVRP / "A-n32-k5.vrp"), "--time-limit", "2", "--seed", "1"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    assert set(doc) >= {"instance", "cost", "routes", "vehicles", "time_s", "feasible"}
    assert doc["instance"] == "A-n32-k5" and doc["feasible"] and doc["vehicles"] == len(doc["routes"])
    assert 784 <= doc["cost"] <= 784 * 1.05


def test_solve_on_a_missing_file_says_so(tmp_path):
    out = subprocess.run([SOLVE, "--instance", str(tmp_path / "x.vrp")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "No such file" in out.stderr and "Traceback" not in out.stderr


def test_solve_with_a_fixed_fleet_counts_vehicles():
    out = subprocess.run([SOLVE, "--instance", str(CVRP / "A-n32-k5.vrp"), "--time-limit", "2", "--vehicles", "5"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    assert doc["feasible"] and doc["vehicles"] <= 5
    refused = subprocess.run([SOLVE, "--instance", str(CVRP / "A-n32-k5.vrp"), "--vehicles", "4"],
                             capture_output=True, text=True, timeout=300)
    assert refused.returncode == 2 and "exceeds 4 vehicles" in refused.stderr and "Traceback" not in refused.stderr
