"""A study flown on Dask distributed: each mission at each sweep point read, its terrain
layers and take-off plan made once here and shipped once to every worker (scattered), then
every draw x policy a task; rows written once by their draw id into draws.parquet (saved as
they come, so an interrupted study, or one whose worker died, goes on where it stopped)."""
import logging
import os
import sys
import time

import pyarrow as pa
import pyarrow.parquet as pq
import yaml

from router.mission import MissionError, load_mission_doc

from ..adaptive import load_inputs, take_off
from .draws import draw_id, draw_of, point_doc, point_label
from .flight import ROW_FIELDS, fly_draw
from .spec import StudyError

SAVE_EVERY_S = 5.0
TABLE = "draws.parquet"


class Table:
    """The study's rows, keyed by draw id; saved whole, atomically (a temporary file renamed)."""

    def __init__(self, path):
        self.path = path
        self.rows = {}
        self.received_twice = 0         # rows of a draw already in the table (not written again)
        self.flown_s = 0.0              # wall time of the draws (from the first task to the last row)
        if os.path.exists(path):
            for row in pq.read_table(path).to_pylist():
                self.rows[row["draw_id"]] = row

    def add(self, row) -> bool:
        """False (and nothing written) for a draw already in the table."""
        if row["draw_id"] in self.rows:
            self.received_twice += 1
            return False
        self.rows[row["draw_id"]] = row
        return True

    def save(self):
        rows = sorted(self.rows.values(), key=lambda r: r["draw_id"])
        table = pa.Table.from_pylist([{k: r[k] for k in ROW_FIELDS} for r in rows])
        tmp = f"{self.path}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, self.path)


def project_file(name):
    """A config file of the project (config/...), wherever the study is started from."""
    return os.path.join(os.environ.get("SWARM_ROOT", os.getcwd()), name)


CONFIGS = dict(terrain="config/terrain.yaml", formation="config/formation.yaml", planner="config/planner.yaml")


def prepare(study, out_dir, say, configs=None):
    """[(mission label, point, mission file written, its document, Inputs with the take-off
    plan)] for every mission x sweep point; StudyError names what is wrong. configs: the
    terrain, formation and planner files instead of the project's (CONFIGS)."""
    configs = {k: (configs or {}).get(k) or project_file(v) for k, v in CONFIGS.items()}
    os.makedirs(os.path.join(out_dir, "missions"), exist_ok=True)
    groups = []
    for m in study.missions:
        base = load_mission_doc(m.path)
        for i, point in enumerate(study.points()):
            where = f"study {study.path}: {m.label}" + (f" at {point_label(point)}" if point else "")
            try:
                doc = point_doc(base, point)
            except ValueError as exc:
                raise StudyError(f"{where}: sweep {exc}") from None
            path = os.path.join(out_dir, "missions", f"{m.label}{f'_point{i}' if point else ''}.yaml")
            with open(path, "w") as handle:
                yaml.safe_dump(doc, handle, sort_keys=False)
            formation = ((doc.get("simulation") or {}).get("formation")) or None
            try:
                inputs = load_inputs(path, configs["terrain"], configs["formation"], configs["planner"],
                                     dem=m.terrain or None, formation_overrides=formation)
                t0 = time.perf_counter()
                take_off(inputs)
            except MissionError as exc:
                raise StudyError(f"{where}: {exc}") from None
            if study.draw.targets_of_opportunity is not None and not doc.get("search_areas"):
                raise StudyError(f"study {study.path}: draw.targets_of_opportunity: {m.label} has no "
                                 "search_areas to place them in")
            lose = study.draw.lose_subswarm
            if lose is not None and lose.at_s[1] >= inputs.mission.duration_s:
                raise StudyError(f"study {study.path}: draw.lose_subswarm.at_s: {lose.at_s[1]:g} s is not within "
                                 f"{m.label}'s simulation.duration_s {inputs.mission.duration_s:g} s")
            say(f"study: {m.label}{' ' + point_label(point) if point else ''}: take-off plan made in "
                f"{time.perf_counter() - t0:.1f} s ({len(inputs.take_off[1])} sub-swarms fly)")
            groups.append((m.label, point, path, doc, inputs))
    return groups


def connect(scheduler=None, workers=None):
    """(client, cluster or None): a LocalCluster of `workers` processes (default one a core),
    started here, or the cluster of the scheduler at `scheduler` (tcp://HOST:PORT)."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError) as exc:
            raise StudyError(f"--scheduler {scheduler}: no Dask scheduler answers there ({exc})") from None
    cluster = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


class Progress:
    """Draws done, their rate and the ETA: a bar on a terminal, a plain line each 5 % otherwise."""

    def __init__(self, total, done=0):
        self.total, self.start_done, self.t0 = total, done, time.monotonic()
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, initial=done, unit="draw", desc="study", file=sys.stderr)
        self.next_line = done

    def update(self, done):
        if self.bar is not None:
            self.bar.update(done - self.bar.n)
            return
        if done >= self.next_line or done == self.total:
            rate = (done - self.start_done) / max(time.monotonic() - self.t0, 1e-9)
            eta = (self.total - done) / rate if rate > 0 else float("inf")
            print(f"study: {done}/{self.total} draws, {rate:.2f} draws/s, ETA {eta:.0f} s", flush=True)
            self.next_line = done + max(1, self.total // 20)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def run(study, out_dir, client, say=print, on_progress=None, draws=None, configs=None):
    """Every draw of the study not yet in out_dir's table, flown on the client's cluster.
    on_progress(done, total, client): after each row (a test kills a worker from it).
    Returns the Table."""
    from dask.distributed import as_completed
    table = Table(os.path.join(out_dir, TABLE))
    groups = prepare(study, out_dir, say, configs)
    n_draws = study.draws if draws is None else draws
    futures, total = [], 0
    t0 = time.monotonic()
    for label, point, path, doc, inputs in groups:
        shipped = client.scatter(inputs, broadcast=True, hash=False)
        subswarms = len(inputs.mission.subswarm_uavs)
        for policy in study.policies:
            for k in range(n_draws):
                key = draw_id(label, policy, point, k)
                total += 1
                if key in table.rows:
                    continue
                meta = dict(draw_id=key, study=study.name, mission=label, policy=policy, point=point_label(point))
                futures.append(client.submit(fly_draw, shipped, doc, path, draw_of(study, k, subswarms),
                                             study.draw, policy, meta, key=f"draw-{key}", retries=3))
    done = total - len(futures)
    if done:
        say(f"study: {done} of {total} draws already in {table.path}: the other {len(futures)} flown")
    progress = Progress(total, done)
    last_save = time.monotonic()
    try:
        for _, row in as_completed(futures, with_results=True):
            if table.add(row):
                done += 1
            progress.update(done)
            if on_progress is not None:
                on_progress(done, total, client)
            if time.monotonic() - last_save > SAVE_EVERY_S:
                table.save()
                last_save = time.monotonic()
    finally:
        table.flown_s = time.monotonic() - t0
        progress.close()
        table.save()
    return table
