"""`study FILE`: a Monte Carlo study of missions x policies x sweep points, every draw flown
by the batch engine (the router's own code, no ROS) on Dask distributed: a LocalCluster of a
worker per core by default, or a cluster of your machines with --scheduler. Ends with
`study: results: DIR` (draws.parquet, report.html, and the mission file of every point)."""
import argparse
import hashlib
import json
import os
import signal
import sys

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK

from .spec import StudyError, load_study


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="study", description=__doc__.split("\n\n")[0])
    parser.add_argument("study", help="the study file (YAML)")
    parser.add_argument("--scheduler", help="a Dask scheduler's address, tcp://HOST:8786 (default: a local "
                                            "cluster started and stopped here)")
    parser.add_argument("--workers", type=int, help="local cluster: worker processes (default one a core)")
    parser.add_argument("--out", help="results folder (default studies/<name>); a study started again there "
                                      "skips the draws already in its table")
    parser.add_argument("--draws", type=int, help="draws per mission x policy x point instead of the file's")
    parser.add_argument("--draw-mission", metavar="DRAW_ID",
                        help="write the mission file of one draw (a row's draw_id) and say how to fly it through "
                             "the ROS graph (make mission), instead of running the study")
    parser.add_argument("--terrain-config", help="terrain parameters (default config/terrain.yaml)")
    parser.add_argument("--formation", help="formation parameters (default config/formation.yaml)")
    parser.add_argument("--planner-config", help="planner parameters (default config/planner.yaml)")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers: expected at least 1, got {args.workers}")
    if args.draws is not None and args.draws < 1:
        parser.error(f"--draws: expected at least 1, got {args.draws}")
    return args


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def _write_draw_mission(study, text, out):
    """One draw's mission (the study's point, the draw's seed and loss, the policy's adaptive
    settings) written under out/draws/, and the command that flies it through the graph."""
    import yaml

    from router.mission import MissionError, load_mission_doc

    from .draws import draw_of, drawn_doc, parse_draw_id, point_doc
    try:
        label, policy, point, k = parse_draw_id(text)
        entry = next((m for m in study.missions if m.label == label), None)
        if entry is None:
            raise ValueError(f"no mission {label!r} in the study (missions: {', '.join(m.label for m in study.missions)})")
        if policy not in study.policies or policy == "clairvoyant":
            raise ValueError(f"policy {policy!r}: the graph flies adaptive, frozen or consensus of the study's "
                             f"{', '.join(study.policies)}")
        doc = point_doc(load_mission_doc(entry.path), point)
        draw = draw_of(study, k, len(doc["subswarm_uavs"]))
    except (ValueError, MissionError) as exc:
        print(f"study: error: --draw-mission: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    tag = f"_{hashlib.sha1(json.dumps(point, sort_keys=True).encode()).hexdigest()[:8]}" if point else ""
    path = os.path.join(out, "draws", f"{label}_{policy}{tag}_{k}.yaml")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as handle:
        yaml.safe_dump(drawn_doc(doc, draw, study.draw, policy), handle, sort_keys=False)
    terrain = f" TERRAIN={entry.terrain}" if entry.terrain else ""
    print(f"study: draw {text}: mission {path}")
    print(f"study: fly it through the ROS graph: make mission MISSION={path}{terrain}")
    return EXIT_OK


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    signal.signal(signal.SIGTERM, _interrupt)       # a supervisor's stop: as Ctrl-C, the table kept
    from .engine import connect, run
    from .report import write_report
    try:
        study = load_study(args.study)
    except StudyError as exc:
        print(f"study: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = os.path.abspath(args.out or os.path.join("studies", study.name))
    os.makedirs(out, exist_ok=True)
    if args.draw_mission:
        return _write_draw_mission(study, args.draw_mission, out)
    try:
        client, cluster = connect(args.scheduler, args.workers)
    except StudyError as exc:
        print(f"study: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    try:
        print(f"study: {study.name} on {len(client.scheduler_info()['workers'])} Dask workers "
              f"({args.scheduler or 'a local cluster'})", flush=True)
        configs = dict(terrain=args.terrain_config, formation=args.formation, planner=args.planner_config)
        table = run(study, out, client, draws=args.draws, configs=configs)
        write_report(study, list(table.rows.values()), os.path.join(out, "report.html"))
    except StudyError as exc:
        print(f"study: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"study: interrupted; the draws done are kept in {out}: start it again to go on", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"study: results: {out}", flush=True)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
