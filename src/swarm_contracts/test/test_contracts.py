"""The contracts are the one home of what they hold: the status events are the message's,
and no other source of the workspace spells a topic name, ends a command with a literal exit
status, or reads a process's output with a regular expression."""
import ast
import pathlib
import re

from swarm_contracts import exits, names, schedules, status

ROOT = pathlib.Path(__file__).resolve().parents[3]
CONTRACTS = ROOT / "src" / "swarm_contracts"     # the package and its tests, which spell names on purpose
# a ROS name as a string literal: a topic, service or action of the graph (not a file path)
GRAPH_ROOTS = ("swarm", "mission", "terrain", "terrain_server", "planner_pool", "clock", "process_status",
               "tf_static", "rosout", "parameter_events")
TOPIC_LITERAL = re.compile(r"^~?/(" + "|".join(GRAPH_ROOTS) + r")(/|$)")


def sources():
    """Every Python source of the workspace but the contracts' own: the packages (their tests
    too), the system tests, the benchmarks and the tools."""
    files = [p for p in (ROOT / "src").rglob("*.py") if CONTRACTS not in p.parents and "vendor" not in p.parts
             and "__pycache__" not in p.parts]
    files += list((ROOT / "test").rglob("*.py")) + list((ROOT / "tools").glob("*.py"))
    files += [p for p in (ROOT / "benchmarks").iterdir() if p.is_file() and p.read_text(errors="replace").startswith("#!")]
    assert len(files) > 100
    return files


def literals(tree):
    """(line, text) of every string constant but docstrings, the literal parts of f-strings
    included."""
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            yield node.lineno, node.value


def test_the_status_events_are_the_messages():
    from swarm_msgs.msg import ProcessStatus
    events = {getattr(ProcessStatus, k) for k in dir(ProcessStatus) if k.startswith("EVENT_")}
    assert events == {status.READY, status.BAG_CLOSED, status.SIMULATION_ENDED, status.HOST_DONE, status.ABORTING}


def test_the_exit_statuses_and_schedules_are_distinct():
    codes = [exits.EXIT_OK, exits.EXIT_FAILED, exits.EXIT_BAD_INPUT, exits.EXIT_INCOMPLETE, exits.EXIT_INTERRUPTED]
    assert len(set(codes)) == len(codes) and exits.EXIT_OK == 0
    assert set(schedules.SCHEDULES) == {schedules.LOCKSTEP, schedules.WARP}


def test_state_topics_are_named_and_recognised_by_one_rule():
    assert names.state_topic(7) == "/swarm/uav_7/state" and names.state_topic_uav("/swarm/uav_7/state") == 7
    for other in ("/swarm/uav_x/state", "/swarm/uav_7/fix", "/swarm/tick", "/swarm/uav_/state"):
        assert not names.is_state_topic(other) and names.state_topic_uav(other) is None


def test_no_topic_name_is_spelled_outside_the_contracts():
    found = []
    for path in sources():
        for line, text in literals(ast.parse(path.read_text(), str(path))):
            if TOPIC_LITERAL.match(text) and not any(c.isspace() for c in text):
                found.append(f"{path.relative_to(ROOT)}:{line}: {text!r}")
    assert not found, "topic names spelled outside swarm_contracts.names:\n" + "\n".join(found)


def test_every_command_exits_through_the_named_statuses():
    found = []
    for path in sources():
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "exit" \
                    and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, int):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}: exit({node.args[0].value})")
            if isinstance(node, ast.FunctionDef) and node.name == "main" and "src" in path.relative_to(ROOT).parts:
                for inner in ast.walk(node):
                    if isinstance(inner, ast.Return) and isinstance(inner.value, ast.Constant) \
                            and isinstance(inner.value.value, int) and not isinstance(inner.value.value, bool):
                        found.append(f"{path.relative_to(ROOT)}:{inner.lineno}: return {inner.value.value} in main")
    assert not found, "literal exit statuses (use swarm_contracts.exits):\n" + "\n".join(found)


def test_no_process_output_is_read_with_a_regular_expression():
    """A module of src or test that reads a process's output (its log, its stdout) uses no
    regular expression: what a process tells another comes in a message."""
    found = []
    for path in sources():
        if path.relative_to(ROOT).parts[0] not in ("src", "test"):
            continue
        text = path.read_text()
        if re.search(r"^\s*(import re\b|from re import)", text, re.M) and re.search(r"log_text|stdout|capfd|capsys", text):
            found.append(str(path.relative_to(ROOT)))
    assert not found, "modules that read a process's output with a regular expression:\n" + "\n".join(found)
