"""A sweep: one base scenario run over a grid of parameter values and seeds, one row per run.

A sweep file (``wheelchair-sim sweep SPEC.yaml --out DIR``) names the ``base`` scenario (a
shipped name or a file, relative to the sweep file), the ``parameters`` to vary, each any
``--set`` path (:func:`~.scenario.apply_settings`: ``navigation.r_a``,
``joystick.script.1.forward``) with its values as a list, ``{range: [start, stop, step]}``
(stop excluded, as Python's ``range``), ``{linspace: [a, b, n]}`` or ``{logspace: [a, b, n]}``
(numpy's, so ``10**a .. 10**b``), and the ``seeds``: a list, or a count ``n`` for seeds
``0 .. n-1``. ``mode: product`` (the default) runs every combination of the values, the
parameters in file order and the seeds innermost; ``mode: zip`` pairs the i-th values of every
parameter (all lists of one length), each pair with every seed; no parameters: the base
scenario over the seeds. ``duration`` (s) overrides the base scenario's.

:func:`load_sweep` expands the grid to its :class:`Run` s, each with its id (``r00000``, its
place in the grid), and loads every distinct combination of settings once, so an unknown path
or a bad value is a ConfigError naming the field before anything runs; so is an empty grid.

Each run is the lockstep scenario as ``wheelchair-sim run`` runs it (:func:`run_row`, in a
worker process), its figures flattened into a row (:func:`flat_metrics`): the swept values, the
seed, every metric of ``metrics.json`` but the per-link statistics, each criterion's verdict
and actual value, and the run's own columns (:data:`RUN_COLUMNS`: wall time, the worker's pid
and resident memory), which alone may differ between two sweeps of one file. The runners
(:func:`serial_rows`, :func:`pool_rows` on a ``concurrent.futures`` process pool with the spawn
start method, :func:`dask_rows` on a Dask distributed cluster) yield rows as runs finish;
:class:`Results` appends each to ``DIR/runs.csv`` at once, so an interrupted sweep keeps what is
done and ``--resume`` skips those runs (it runs again those that raised), and at the end
rewrites the CSV sorted by run id and writes ``DIR/runs.parquet`` (pyarrow). A run that raises
is a row with its ``error``, not the end of the sweep (on Dask after one retry).
:func:`summary_table` and :func:`summary_plot` (a metric against the first swept parameter, one
line per value of the second, min..max over the seeds shaded; matplotlib, imported then only)
sum the rows up.
"""
from __future__ import annotations

import contextlib
import csv
import gc
import logging
import math
import os
import signal
import threading
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any, Literal, Union

import numpy as np
import pydantic
import yaml

from .. import config
from ..config import ConfigError, StrictConfig
from . import wire
from .scenario import load_scenario

RUN_COLUMNS = ("wall_time_s", "worker", "rss_mb")
"""The columns that describe how a run ran, not what it found: they differ between sweeps."""

CSV_NAME = "runs.csv"
PARQUET_NAME = "runs.parquet"


class Range(StrictConfig):
    range: tuple[float, float, float]

    def values(self) -> list[float]:
        start, stop, step = self.range
        if step == 0:
            raise ValueError("range step must not be 0")
        return [_plain(v) for v in np.arange(start, stop, step)]


class Linspace(StrictConfig):
    linspace: tuple[float, float, pydantic.NonNegativeInt]

    def values(self) -> list[float]:
        return [_plain(v) for v in np.linspace(*self.linspace)]


class Logspace(StrictConfig):
    logspace: tuple[float, float, pydantic.NonNegativeInt]

    def values(self) -> list[float]:
        return [_plain(v) for v in np.logspace(*self.logspace)]


Scalar = Union[pydantic.StrictBool, pydantic.StrictInt, float, str]


class SweepSpec(StrictConfig):
    """A sweep file (see the module docstring)."""

    base: str = pydantic.Field(description="the base scenario: a shipped name or a file")
    parameters: dict[str, Union[list[Scalar], Range, Linspace, Logspace]] = pydantic.Field(
        description="--set path -> its values")
    seeds: Union[list[pydantic.NonNegativeInt], pydantic.NonNegativeInt] = pydantic.Field(
        1, description="the seeds, or how many (0 .. n-1)")
    mode: Literal["product", "zip"] = "product"
    duration: pydantic.PositiveFloat | None = None

    def seed_list(self) -> list[int]:
        return list(range(self.seeds)) if isinstance(self.seeds, int) else list(self.seeds)


def _plain(value: Any) -> Any:
    """A numpy scalar as a plain Python number, integral floats as ints (``5.0`` -> ``5``)."""
    value = value.item() if isinstance(value, np.generic) else value
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return round(value, 12) if isinstance(value, float) else value


@dataclass(frozen=True)
class Run:
    """One run of a sweep: its ``id`` (its place in the grid), swept ``values`` (path ->
    value) and ``seed``."""

    id: str
    values: dict[str, Any]
    seed: int

    def settings(self) -> tuple[str, ...]:
        return tuple(f"{path}={_yaml(value)}" for path, value in self.values.items())


def _yaml(value: Any) -> str:
    """A value as ``--set`` reads it back (YAML): ``"5"`` stays a string, ``1e-05`` a number."""
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


@dataclass(frozen=True)
class Sweep:
    """A sweep file read, expanded and checked: its ``base`` scenario (a shipped name, or a
    file's absolute path), ``runs`` and ``duration`` override."""

    source: str
    base: str
    parameters: tuple[str, ...]
    runs: tuple[Run, ...]
    duration: float | None = None


def load_sweep(path: str | Path) -> Sweep:
    """The sweep file at ``path``, its grid expanded and every distinct combination of settings
    loaded once (an unknown ``--set`` path is a ConfigError naming it), before anything runs."""
    path = Path(path)
    spec = config.load(SweepSpec, path)
    beside = path.parent / spec.base
    try:
        # a shipped scenario goes to the workers by name, to be found in their own install
        # (another machine's); a file by its absolute path, which they must see too
        base = str(beside.resolve()) if beside.suffix in (".yaml", ".yml") else spec.base
        load_scenario(base)  # the base as it is, before any setting
    except ConfigError as error:
        raise ConfigError(f"{path}: base: {error}") from None
    runs = expand(spec, str(path))
    checked: set[tuple[str, ...]] = set()
    for run in runs:
        if run.settings() not in checked:
            checked.add(run.settings())
            try:
                load_scenario(base, run.settings(), seed=run.seed,
                              **({"duration": spec.duration} if spec.duration else {}))
            except ConfigError as error:
                detail = str(error) if "--set" in str(error) else f"{' '.join(run.settings())}: {error}"
                raise ConfigError(f"{path}: parameters: {detail}") from None
    return Sweep(str(path), base, tuple(spec.parameters), tuple(runs), spec.duration)


def expand(spec: SweepSpec, source: str = "<sweep>") -> list[Run]:
    """The runs of ``spec`` in grid order (see the module docstring); an empty grid is a
    ConfigError naming what is empty."""
    values: dict[str, list] = {}
    for name, given in spec.parameters.items():
        try:
            values[name] = given if isinstance(given, list) else given.values()
        except ValueError as error:
            raise ConfigError(f"{source}: parameters.{name}: {error}") from None
        if not values[name]:
            raise ConfigError(f"{source}: parameters.{name}: no values: the grid is empty")
    seeds = spec.seed_list()
    if not seeds:
        raise ConfigError(f"{source}: seeds: no seeds: the grid is empty")
    if spec.mode == "zip":
        lengths = {name: len(v) for name, v in values.items()}
        if len(set(lengths.values())) > 1:
            raise ConfigError(f"{source}: parameters: mode zip needs lists of one length, not "
                              + ", ".join(f"{name}: {n}" for name, n in lengths.items()))
        combinations = list(zip(*values.values()))
    else:
        combinations = list(product(*values.values()))
    names = list(values)
    grid = [(dict(zip(names, combination)), seed) for combination in combinations for seed in seeds]
    width = max(5, len(str(len(grid) - 1)))
    return [Run(f"r{index:0{width}d}", swept, seed) for index, (swept, seed) in enumerate(grid)]


@dataclass(frozen=True)
class RunTask:
    """What a worker needs to run one :class:`Run` (plain data, so it pickles to any worker)."""

    run: Run
    base: str
    duration: float | None = None
    keep_dir: str | None = None


def tasks(sweep: Sweep, keep_dir: Path | None = None) -> list[RunTask]:
    return [RunTask(run, sweep.base, sweep.duration,
                    str(keep_dir / run.id) if keep_dir is not None else None) for run in sweep.runs]


def _rss_mb() -> float | None:
    """This process's resident memory now (MiB), from ``/proc/self/statm`` (Linux)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return None
    return round(pages * os.sysconf("SC_PAGE_SIZE") / 2**20, 1)


def run_row(task: RunTask) -> dict[str, Any]:
    """``task``'s run in lockstep, judged, as its row (what a worker runs)."""
    from .suite import run_outcome  # noqa: PLC0415 (pybullet is loaded in the worker only)

    run = task.run
    started = time.perf_counter()
    loaded = load_scenario(task.base, run.settings(), seed=run.seed,
                           **({"duration": task.duration} if task.duration else {}))
    keep = Path(task.keep_dir) if task.keep_dir else None
    if keep is not None:
        keep.mkdir(parents=True, exist_ok=True)
    outcome = run_outcome(loaded, keep)
    row = {**identity(run), **flat_metrics(outcome.metrics.as_dict()), "error": None,
            "wall_time_s": round(time.perf_counter() - started, 3), "worker": os.getpid()}
    # The run's nodes, plant and bus refer to one another: freed by the cycle collector, which
    # left to itself lets several finished runs pile up in a worker's heap; and the wire's
    # cache of frame sizes, filled as the run went, would pin the heap the run leaves. With
    # both, a worker's resident memory crept up by 4 MiB over a hundred runs; freed here, each
    # run starts on the last one's memory (benchmarks/sweep_speed.py measures it).
    del outcome, loaded
    wire.forget()
    gc.collect()
    row["rss_mb"] = _rss_mb()
    return row


def identity(run: Run) -> dict[str, Any]:
    return {"run_id": run.id, **run.values, "seed": run.seed}


def error_row(run: Run, error: BaseException) -> dict[str, Any]:
    """The row of a run that raised: what it is, and the error."""
    return {**identity(run), "error": f"{type(error).__name__}: {error}"}


def flat_metrics(document: dict[str, Any]) -> dict[str, Any]:
    """A ``metrics.json`` document as one flat row: numbers as they are, the final pose and
    goal as ``final_x`` ..., lists joined, per-link statistics left out (they are per node),
    each criterion as ``NAME.ok`` and ``NAME.actual``."""
    row: dict[str, Any] = {}
    for key, value in document.items():
        if key == "links":
            continue
        if key == "final_pose":
            row.update({f"final_{k}": v for k, v in value.items()})
        elif key == "goal":
            row["goal_x"], row["goal_y"] = value[:2]
        elif key == "failsafe_events":
            row["failsafe_events"] = len(value)
        elif key == "collided_with":
            row[key] = ";".join(map(str, value))
        elif key == "criteria":
            for criterion in value:
                row[f"{criterion['name']}.ok"] = criterion["ok"]
                actual = criterion["actual"]
                row[f"{criterion['name']}.actual"] = (
                    actual if actual is None or isinstance(actual, (bool, int, float, str)) else str(actual))
        else:
            row[key] = value
    return row


# -- runners: each yields rows as runs finish ------------------------------------------------

def serial_rows(todo: Sequence[RunTask]) -> Iterator[dict[str, Any]]:
    """Each run in this process, in turn."""
    for task in todo:
        try:
            yield run_row(task)
        except Exception as error:  # noqa: BLE001 -- a failed run is a row, not the sweep's end
            yield error_row(task.run, error)


def pool_rows(todo: Sequence[RunTask], workers: int) -> Iterator[dict[str, Any]]:
    """The runs on ``workers`` spawned processes (``concurrent.futures``); on Ctrl-C (or the
    consumer stopping) the pending runs are cancelled and the running ones left to end."""
    import multiprocessing  # noqa: PLC0415
    from concurrent.futures import ProcessPoolExecutor, as_completed  # noqa: PLC0415

    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    try:
        futures = {pool.submit(run_row, task): task for task in todo}
        for future in as_completed(futures):
            error = future.exception()
            yield future.result() if error is None else error_row(futures[future].run, error)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def dask_client(address: str, workers: int):
    """A Dask distributed client: ``local`` starts a LocalCluster of ``workers`` processes,
    one thread each and no dashboard; any other address is a running scheduler's
    (``tcp://host:8786``), which must answer within 5 s."""
    try:
        import distributed  # noqa: PLC0415
    except ImportError:
        raise ConfigError("--dask: needs the 'distributed' package (pip install distributed)") from None
    if address == "local":
        import dask  # noqa: PLC0415

        # Dask's statistical profiler samples every worker thread's stack every 10 ms, taking
        # the GIL from the run each time (a 10 s run took 12 % longer with it on this machine); a sweep's tasks are
        # all one function, so it would tell nothing. A remote cluster's workers choose for
        # themselves (DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False, see the README).
        with _ctrl_c_for_this_process_only(), dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = distributed.LocalCluster(processes=True, n_workers=workers, threads_per_worker=1,
                                               dashboard_address=None, silence_logs=logging.ERROR)
        return distributed.Client(cluster)
    try:
        return distributed.Client(address, timeout="5s")
    except (OSError, TimeoutError, ValueError) as error:
        raise ConfigError(f"--dask {address}: no Dask scheduler answers there ({error})") from None


@contextlib.contextmanager
def _ctrl_c_for_this_process_only():
    """SIGINT ignored while worker processes start, so that they inherit that: a Ctrl-C at the
    terminal then reaches this process alone, which closes the cluster (without it, each Dask
    worker prints its own KeyboardInterrupt traceback)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def close_dask(client) -> None:
    cluster = client.cluster
    client.close()
    if cluster is not None:
        cluster.close()


def dask_rows(todo: Sequence[RunTask], client) -> Iterator[dict[str, Any]]:
    """The runs on a Dask cluster: submitted impure (identical arguments are still distinct
    runs), each retried once where it raises, then its error is its row."""
    import distributed  # noqa: PLC0415

    futures = client.map(run_row, list(todo), pure=False, retries=1,
                         key=[f"sweep-run-{task.run.id}-seed{task.run.seed}-{os.getpid()}-{time.time_ns()}"
                              for task in todo])
    runs = {future.key: task.run for future, task in zip(futures, todo)}
    try:
        for future in distributed.as_completed(futures):
            try:
                row = future.result()
            except Exception as error:  # noqa: BLE001 -- after its retry, a failed run is a row
                row = error_row(runs[future.key], error)
            yield row
    finally:
        client.cancel(futures)


# -- results ---------------------------------------------------------------------------------

def _parse(text: str) -> Any:
    """A CSV cell read back: empty is None, then bool, int, float, or the text."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


@dataclass
class Results:
    """A sweep's rows in ``out_dir``: appended to ``runs.csv`` as they come (a new column
    rewrites the file), and at :meth:`finish` the CSV sorted by run id and ``runs.parquet``."""

    out_dir: Path
    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    columns: list[str] = field(default_factory=list)

    @property
    def csv_path(self) -> Path:
        return self.out_dir / CSV_NAME

    @classmethod
    def open(cls, out_dir: Path, resume: bool, runs: Sequence[Run] = ()) -> Results:
        """Results in ``out_dir``: resumed from its ``runs.csv`` (its finished rows kept, each
        checked against the sweep's run of that id), or a new file, which is never one that
        holds rows (a ConfigError: a long sweep is not lost to a missing ``--resume``)."""
        results = cls(out_dir)
        if resume and results.csv_path.is_file():
            by_id = {run.id: run for run in runs}
            with results.csv_path.open(newline="") as file:
                reader = csv.DictReader(file)
                results.columns = list(reader.fieldnames or [])
                for line in reader:
                    row = {key: _parse(value) for key, value in line.items()}
                    run = by_id.get(row.get("run_id"))
                    if run is None or any(row.get(k) != v for k, v in identity(run).items()):
                        raise ConfigError(f"--resume: {results.csv_path}: row {row.get('run_id')} is "
                                          "not a run of this sweep file; give another --out")
                    if row.get("error") is None:  # a failed run is run again
                        results.rows[row["run_id"]] = row
            results._rewrite()
        elif results.csv_path.is_file() and len(results.csv_path.read_text().splitlines()) > 1:
            raise ConfigError(f"--out {out_dir}: {CSV_NAME} holds rows of a sweep: --resume to go on "
                              "with it, or give another --out")
        return results

    def done(self) -> set[str]:
        return set(self.rows)

    def add(self, row: dict[str, Any]) -> None:
        self.rows[row["run_id"]] = row
        new = [key for key in row if key not in self.columns]
        if new or not self.csv_path.is_file():
            self.columns += new
            self._rewrite()
            return
        with self.csv_path.open("a", newline="") as file:
            csv.DictWriter(file, self.columns, restval="").writerow(_cells(row))

    def _rewrite(self, rows: Iterable[dict[str, Any]] | None = None) -> None:
        partial = self.csv_path.with_suffix(".csv.partial")
        with partial.open("w", newline="") as file:
            writer = csv.DictWriter(file, self.columns, restval="")
            writer.writeheader()
            writer.writerows(_cells(row) for row in (self.rows.values() if rows is None else rows))
        partial.replace(self.csv_path)

    def sorted_rows(self) -> list[dict[str, Any]]:
        return [self.rows[run_id] for run_id in sorted(self.rows)]

    def finish(self) -> Path:
        """The CSV rewritten sorted by run id, and the Parquet file beside it (its path)."""
        import pyarrow as pa  # noqa: PLC0415
        import pyarrow.parquet as pq  # noqa: PLC0415

        rows = self.sorted_rows()
        self._rewrite(rows)
        table = pa.Table.from_pylist([{column: row.get(column) for column in self.columns} for row in rows])
        pq.write_table(table, self.out_dir / PARQUET_NAME)
        return self.out_dir / PARQUET_NAME


def _cells(row: dict[str, Any]) -> dict[str, Any]:
    return {key: "" if value is None else value for key, value in row.items()}


# -- the summary -----------------------------------------------------------------------------

SUMMARY_METRICS = ("min_clearance_m", "max_jerk", "time_to_goal_s", "max_deviation_from_human_m",
                   "path_length_m")


def _finite(values: Iterable[Any]) -> list[float]:
    return [float(v) for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)
            and math.isfinite(v)]


def summary_table(rows: Sequence[dict[str, Any]], parameter: str | None,
                  metrics: Sequence[str] = SUMMARY_METRICS, limit: int = 3) -> str:
    """Per value of ``parameter`` (the first swept one; None: all rows as one): how many runs,
    how many passed, and the mean [min, max] of up to ``limit`` of ``metrics`` that the rows
    measured."""
    shown = [m for m in metrics if _finite(row.get(m) for row in rows)][:limit]
    groups: dict[Any, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault(row.get(parameter) if parameter else "all", []).append(row)
    header = [parameter or "runs", "runs", "passed", "failed to run"] + [f"{m} mean [min, max]" for m in shown]
    lines = [header]
    for value in sorted(groups, key=lambda v: (isinstance(v, str), v)):
        group = groups[value]
        cells = [str(value), str(len(group)), str(sum(row.get("verdict") == "pass" for row in group)),
                 str(sum(row.get("error") is not None for row in group))]
        for metric in shown:
            found = _finite(row.get(metric) for row in group)
            cells.append(f"{sum(found) / len(found):.3f} [{min(found):.3f}, {max(found):.3f}]"
                         if found else "-")
        lines.append(cells)
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip()
                     for line in lines)


def comparable(row: dict[str, Any]) -> dict[str, Any]:
    """A row without its :data:`RUN_COLUMNS`: what two sweeps of one file must agree on."""
    return {key: value for key, value in row.items() if key not in RUN_COLUMNS}


# -- a whole sweep ---------------------------------------------------------------------------

def execute(sweep: Sweep, out_dir: Path, workers: int | None = None, resume: bool = False,
            dask: str | None = None, keep_runs: bool = False, progress: bool = False,
            limit: int | None = None) -> tuple[Results, int]:
    """``sweep`` run into ``out_dir``: the runs not yet in its CSV (``resume``), at most
    ``limit`` of them, serially (``workers`` 1), on a process pool of ``workers`` (default: the
    machine's cores) or on Dask (``dask``: ``local`` or a scheduler's address); the
    :class:`Results` finished and how many runs this call ran. Ctrl-C ends it early: the rows
    written are kept and the files finished, then KeyboardInterrupt goes on up."""
    from tqdm import tqdm  # noqa: PLC0415

    workers = workers or os.cpu_count() or 1
    results = Results.open(out_dir, resume, sweep.runs)
    client = dask_client(dask, workers) if dask else None  # an unreachable one: before any run
    try:
        todo = [task for task in tasks(sweep, out_dir / "runs" if keep_runs else None)
                if task.run.id not in results.done()][:limit]
        rows = (dask_rows(todo, client) if client is not None else
                serial_rows(todo) if workers == 1 or len(todo) <= 1 else pool_rows(todo, min(workers, len(todo))))
        ran = 0
        with tqdm(total=len(todo), unit="run", disable=not progress, dynamic_ncols=True) as bar:
            try:
                for row in rows:
                    results.add(row)
                    ran += 1
                    bar.update()
            finally:
                rows.close()  # pending runs cancelled, the pool or the futures let go
                results.finish()
    finally:
        if client is not None:
            close_dask(client)
    return results, ran


def summary_metric(rows: Sequence[dict[str, Any]], metrics: Sequence[str] = SUMMARY_METRICS) -> str | None:
    """The first of ``metrics`` that differs between the rows, else the first they measured."""
    measured = [m for m in metrics if _finite(row.get(m) for row in rows)]
    return next((m for m in measured if len(set(_finite(row.get(m) for row in rows))) > 1),
                measured[0] if measured else None)


def summary_plot(rows: Sequence[dict[str, Any]], parameters: Sequence[str], metric: str,
                 path: Path) -> Path | None:
    """``metric`` against the first swept parameter, one line per value of the second (if
    any): the mean over the seeds, their min..max shaded, as a PNG at ``path``; None when the
    first parameter is not numeric or nothing was measured."""
    if not parameters or not _finite(row.get(metric) for row in rows):
        return None
    x_name, line_name = parameters[0], parameters[1] if len(parameters) > 1 else None
    if len(_finite(row.get(x_name) for row in rows)) != len(rows):
        return None
    import matplotlib  # noqa: PLC0415 (never imported by a run)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    lines: dict[Any, dict[float, list[float]]] = {}
    for row in rows:
        value = row.get(metric)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
            lines.setdefault(row.get(line_name) if line_name else None, {}).setdefault(
                float(row[x_name]), []).append(float(value))
    figure, axes = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    for label in sorted(lines, key=lambda v: (isinstance(v, str), v if v is not None else 0)):
        xs = sorted(lines[label])
        ys = [lines[label][x] for x in xs]
        drawn = axes.plot(xs, [sum(y) / len(y) for y in ys], marker="o",
                          label=f"{line_name} = {label}" if line_name else None)
        axes.fill_between(xs, [min(y) for y in ys], [max(y) for y in ys], alpha=0.2,
                          color=drawn[0].get_color())
    axes.set_xlabel(x_name)
    axes.set_ylabel(f"{metric} (mean; min..max over seeds)")
    if line_name:
        axes.legend()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path
