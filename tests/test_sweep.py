"""Sweeps: a 2 x 2 x 2-seed grid of the scripted joystick drive gives the same rows serially, on
a process pool of 2 and on a local Dask cluster; an interrupted sweep resumes without running
its finished runs again; bad sweep files and an unreachable Dask scheduler are refused (exit 2)."""
import csv
import gc
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from wheelchair_sim.cli import main
from wheelchair_sim.plant.simulation import Plant
from wheelchair_sim.runtime import sweep, wire

GRID = {"base": "joystick_drive", "duration": 2.0, "seeds": 2,
        "parameters": {"joystick.script.1.forward": [400, 600],   # the stick ahead from 0.5 s
                       "joystick.script.1.turn": [0, 100]}}


def sweep_file(folder: Path, **changes) -> Path:
    path = folder / "sweep.yaml"
    path.write_text(yaml.safe_dump({**GRID, **changes}))
    return path


def csv_rows(out: Path) -> list[dict]:
    with (out / sweep.CSV_NAME).open(newline="") as file:
        return list(csv.DictReader(file))


def comparable(rows: list[dict]) -> list[dict]:
    return [sweep.comparable(row) for row in rows]


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> list[dict]:
    """The grid's rows, run in this process."""
    folder = tmp_path_factory.mktemp("serial")
    plan = sweep.load_sweep(sweep_file(folder))
    results, ran = sweep.execute(plan, folder, workers=1)
    assert ran == 8
    return csv_rows(folder)


def test_the_grid_is_the_product_of_the_values_with_the_seeds_innermost(tmp_path):
    runs = sweep.load_sweep(sweep_file(tmp_path)).runs
    assert [(tuple(run.values.values()), run.seed) for run in runs] == [
        ((forward, turn), seed) for forward in (400, 600) for turn in (0, 100) for seed in (0, 1)]
    assert [run.id for run in runs] == [f"r{index:05d}" for index in range(8)]


def test_zip_pairs_the_values_and_ranges_expand():
    spec = sweep.SweepSpec(base="joystick_drive", mode="zip", seeds=[7],
                           parameters={"navigation.r_a": {"linspace": [0, 1, 3]},
                                       "navigation.horizon": {"range": [2, 8, 2]}})
    assert [(run.values, run.seed) for run in sweep.expand(spec)] == [
        ({"navigation.r_a": 0, "navigation.horizon": 2}, 7),
        ({"navigation.r_a": 0.5, "navigation.horizon": 4}, 7),
        ({"navigation.r_a": 1, "navigation.horizon": 6}, 7)]


def test_swept_values_reach_the_scenario_as_they_were_given():
    spec = sweep.SweepSpec(base="joystick_drive", parameters={
        "navigation.r_a": {"logspace": [-5, -3, 3]}, "navigation.mode": ["manual", "5"]})
    for run in sweep.expand(spec):
        assert {setting.split("=", 1)[0]: yaml.safe_load(setting.split("=", 1)[1])
                for setting in run.settings()} == run.values  # 1e-05 a number, "5" a string


def test_each_run_is_a_row_with_its_values_seed_metrics_and_criteria(serial):
    assert [row["run_id"] for row in serial] == [f"r{index:05d}" for index in range(8)]
    first = serial[0]
    assert (first["joystick.script.1.forward"], first["joystick.script.1.turn"], first["seed"]) == ("400", "0", "0")
    assert {"min_clearance_m", "max_jerk", "verdict", "no_collision.ok", "min_clearance.actual",
            "wall_time_s", "worker", "rss_mb"} <= set(first)
    assert all(row["error"] == "" and row["verdict"] == "pass" for row in serial)
    # the swept stick matters: a faster push drives further in the same 2 s
    assert float(serial[4]["path_length_m"]) > float(serial[0]["path_length_m"])


def test_two_workers_give_the_serial_rows_and_parquet_holds_them(serial, tmp_path):
    plan = sweep.load_sweep(sweep_file(tmp_path))
    results, ran = sweep.execute(plan, tmp_path, workers=2)
    assert ran == 8
    assert comparable(csv_rows(tmp_path)) == comparable(serial)
    assert str(os.getpid()) not in {row["worker"] for row in csv_rows(tmp_path)}  # run elsewhere
    table = pq.read_table(tmp_path / sweep.PARQUET_NAME).to_pylist()
    assert [row["run_id"] for row in table] == [row["run_id"] for row in serial]
    assert table[0]["min_clearance_m"] == float(serial[0]["min_clearance_m"])


def test_a_local_dask_cluster_gives_the_serial_rows(serial, tmp_path, capsys):
    assert main(["sweep", str(sweep_file(tmp_path)), "--out", str(tmp_path / "out"),
                 "--dask", "local", "--workers", "2", "--quiet"]) == 0
    assert comparable(csv_rows(tmp_path / "out")) == comparable(serial)
    out = capsys.readouterr().out
    assert "joystick.script.1.forward" in out  # the summary table's first column
    assert (tmp_path / "out" / "summary.png").stat().st_size > 0 and "summary plot" in out


def test_a_scheduler_and_workers_started_apart_give_the_serial_rows(serial, tmp_path):
    """The README's cluster: ``dask scheduler`` and ``dask worker`` as processes of their own
    (on loopback here), the workers started without the profiler, the sweep pointed at the
    scheduler's address."""
    import distributed  # noqa: PLC0415

    dask = str(Path(sys.executable).with_name("dask"))
    scheduler_file = tmp_path / "scheduler.json"
    environment = {**os.environ, "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False"}
    started = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                 "--scheduler-file", str(scheduler_file)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        started.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(scheduler_file),
                                         "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
                                        env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with distributed.Client(scheduler_file=str(scheduler_file), timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
            address = client.scheduler.address
            profiling = client.run(lambda dask_worker: "profile" in dask_worker.periodic_callbacks)
            assert main(["sweep", str(sweep_file(tmp_path)), "--out", str(tmp_path / "out"),
                         "--dask", address, "--quiet", "--no-plot"]) == 0
    finally:
        for process in reversed(started):
            process.terminate()
            process.wait(timeout=60)
    assert comparable(csv_rows(tmp_path / "out")) == comparable(serial)
    assert list(profiling.values()) == [False, False]


def test_a_run_that_raises_is_a_row_with_its_error_and_the_sweep_goes_on(tmp_path):
    plan = sweep.load_sweep(sweep_file(tmp_path))
    good = sweep.tasks(plan)[0]
    broken = sweep.RunTask(sweep.Run("r00001", {}, 0), str(tmp_path / "gone.yaml"), 1.0)
    rows = sorted(sweep.pool_rows([good, broken], workers=2), key=lambda row: row["run_id"])
    assert rows[0]["error"] is None and rows[0]["verdict"] == "pass"
    assert "gone.yaml" in rows[1]["error"] and "verdict" not in rows[1]


def test_a_run_that_fails_on_dask_is_retried_then_its_row_carries_the_error(tmp_path):
    broken = sweep.RunTask(sweep.Run("r00000", {}, 0), str(tmp_path / "gone.yaml"), 1.0)
    client = sweep.dask_client("local", 1)
    try:
        [row] = list(sweep.dask_rows([broken], client))
        attempts = client.run_on_scheduler(lambda dask_scheduler: sum(
            1 for key, _, finish, *_ in dask_scheduler.transition_log
            if str(key).startswith("sweep-run-r00000") and finish == "processing"))
        profiling = client.run(lambda dask_worker: "profile" in dask_worker.periodic_callbacks)
    finally:
        sweep.close_dask(client)
    assert row["run_id"] == "r00000" and "gone.yaml" in row["error"]
    assert attempts == 2  # run, then retried once
    assert list(profiling.values()) == [False]  # no sampler taking the GIL from the runs


def test_a_worker_runs_each_run_on_the_memory_the_last_one_left(tmp_path):
    """After a run, its frame sizes are forgotten and its object graph collected: nothing of it
    stays in the worker's heap for the next run."""
    def plants() -> int:  # alive, whether or not anything still reaches them
        return sum(isinstance(thing, Plant) for thing in gc.get_objects())

    task = sweep.tasks(sweep.load_sweep(sweep_file(tmp_path, duration=1.0, seeds=1)))[0]
    gc.collect()  # what earlier tests left for the collector goes first: it is not this run's
    before = plants()
    row = sweep.run_row(task)
    assert row["error"] is None and row["rss_mb"] > 0
    assert wire.frame_bits.cache_info().currsize == 0
    assert plants() == before  # the run's plant (its nodes refer to it in cycles) already freed


def test_an_interrupted_sweep_resumes_without_running_its_finished_runs(serial, tmp_path):
    plan = sweep.load_sweep(sweep_file(tmp_path))
    _, ran = sweep.execute(plan, tmp_path, workers=1, limit=3)  # cut short after three runs
    assert ran == 3
    before = csv_rows(tmp_path)
    _, ran = sweep.execute(plan, tmp_path, workers=1, resume=True)
    assert ran == 5
    after = csv_rows(tmp_path)
    assert after[:3] == before  # the finished rows as they were: same wall time, same worker
    assert comparable(after) == comparable(serial)


def live_processes(group: int) -> list[str]:
    """The processes of a process group not yet ended (zombies, ended but not yet reaped, left out)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended while read
            continue
        if int(fields[2]) == group and fields[0] != "Z":
            found.append(stat.parent.name)
    return found


def wait_until(condition, what: str, seconds: float, pace) -> None:
    """``pace()`` (a wait of a few ms on what is watched) until ``condition()``, at most ``seconds``."""
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, f"not within {seconds} s: {what}"
        pace()


#: a shell's foreground command: SIGINT at its default, whatever this process inherited (a suite
#: started as a background job of a non-interactive shell has SIGINT ignored, and so would the
#: sweep it starts); the command given after it then runs in its place (exec keeps SIG_DFL)
AS_A_TERMINAL_STARTS_IT = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                           "os.execv(sys.argv[1], sys.argv[1:])")


@pytest.mark.parametrize("where", [["--workers", "2"], ["--workers", "2", "--dask", "local"]],
                         ids=["pool", "dask-local"])
def test_ctrl_c_stops_the_workers_and_keeps_the_rows_written(where, tmp_path):
    """Ctrl-C at the terminal (SIGINT to the sweep's whole process group, once its first row is
    written): the sweep exits 130 and its workers end, its CSV and Parquet hold the finished
    rows, and --resume runs only the others."""
    spec = sweep_file(tmp_path, duration=10.0)  # 8 runs of about 0.5 s of work
    out = tmp_path / "out"
    command = [sys.executable, "-c", AS_A_TERMINAL_STARTS_IT, sys.executable, "-m", "wheelchair_sim.cli",
               "sweep", str(spec), "--out", str(out), "--quiet", "--no-plot", *where]
    sweeping = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)

    def pace() -> None:
        assert sweeping.poll() is None, "the sweep ended before it was interrupted"
        time.sleep(0.02)  # polling the CSV, which the sweep appends to as each run finishes

    try:
        wait_until(lambda: (out / sweep.CSV_NAME).is_file() and csv_rows(out), "a first row", 300, pace)
        os.killpg(sweeping.pid, signal.SIGINT)
        _, err = sweeping.communicate(timeout=120)
    finally:
        if sweeping.poll() is None:
            os.killpg(sweeping.pid, signal.SIGKILL)
    assert sweeping.returncode == 130, err
    assert "--resume runs the rest" in err and "Traceback" not in err
    wait_until(lambda: not live_processes(sweeping.pid), "the workers ended", 60, lambda: time.sleep(0.02))
    kept = [row for row in csv_rows(out) if not row["error"]]
    assert 1 <= len(kept) < 8
    assert pq.read_table(out / sweep.PARQUET_NAME).num_rows == len(csv_rows(out))
    _, ran = sweep.execute(sweep.load_sweep(spec), out, workers=1, resume=True)
    assert ran == 8 - len(kept)
    assert [row for row in csv_rows(out) if row["run_id"] in {k["run_id"] for k in kept}] == kept


def test_a_sweep_over_rows_without_resume_or_into_another_sweeps_rows_is_refused(tmp_path, capsys):
    plan = sweep.load_sweep(sweep_file(tmp_path))
    sweep.execute(plan, tmp_path, workers=1, limit=1)
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "--out", str(tmp_path), "--quiet"]) == 2
    assert "--resume to go on" in capsys.readouterr().err
    other = sweep_file(tmp_path, seeds=[5, 6])
    assert main(["sweep", str(other), "--out", str(tmp_path), "--resume", "--quiet"]) == 2
    assert "--resume" in capsys.readouterr().err


@pytest.mark.parametrize("parameters, named", [
    ({"joystick.scrip.1.forward": [400]}, "scrip"),
    ({"joystick.script.9.forward": [400]}, "joystick.script.9"),
    ({"steering.gain": [1]}, "no node 'steering'"),
    ({"joystick.script.1.forward": []}, "parameters.joystick.script.1.forward: no values"),
    ({"joystick.script.1.forward": {"range": [0, 0, 1]}}, "the grid is empty"),
])
def test_a_bad_parameter_or_an_empty_grid_is_refused_before_anything_runs(parameters, named, tmp_path, capsys):
    assert main(["sweep", str(sweep_file(tmp_path, parameters=parameters)),
                 "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert named in err and "sweep.yaml" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("base, named", [("no_such_scenario", "base: no scenario 'no_such_scenario'"),
                                         ("gone.yaml", "gone.yaml: file not found")])
def test_a_missing_base_scenario_is_named(base, named, tmp_path, capsys):
    assert main(["sweep", str(sweep_file(tmp_path, base=base)), "--out", str(tmp_path / "out")]) == 2
    assert named in capsys.readouterr().err


def test_no_seeds_is_an_empty_grid(tmp_path, capsys):
    assert main(["sweep", str(sweep_file(tmp_path, seeds=[])), "--out", str(tmp_path / "out")]) == 2
    assert "seeds: no seeds" in capsys.readouterr().err


def test_an_unreachable_dask_scheduler_is_named(tmp_path, capsys):
    assert main(["sweep", str(sweep_file(tmp_path)), "--out", str(tmp_path / "out"),
                 "--dask", "tcp://127.0.0.1:1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--dask tcp://127.0.0.1:1" in err and "Traceback" not in err
    assert not (tmp_path / "out" / sweep.CSV_NAME).exists()
