"""Launching a scenario's nodes as processes on a real bus, and keeping them running.

``wheelchair-sim launch SCENARIO --bus PROFILE [--without NODE ...]`` starts one
``wheelchair-sim node NAME`` process per node of the scenario (except those left out, e.g.
``--without joystick`` to make room for a real joystick module on the bus) and supervises them.

The policy, stated once:

- a node process that exits with status 0 has finished (its ``--duration`` ran out) and is
  not restarted;
- a node that fails (non-zero status, killed by a signal) is restarted after
  ``restart_delay`` seconds, at most ``max_restarts`` times (``--restart never``: not at
  all);
- a node that fails with no restart left stops the launch (all nodes, exit status 1), unless
  ``--keep-going``: then it stays down and the others run on (so its peers see it go
  offline);
- SIGINT (Ctrl-C) or SIGTERM to the launcher: every node gets SIGTERM and ``grace`` seconds
  to finish; stragglers are killed.

Exit status: 0 when every node finished or was stopped on request and exited cleanly; 1 when
a node failed beyond its restarts; 2 for a bad scenario or option; 3 when a node had to be
killed at shutdown.
"""
from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass

from ..config import ConfigError
from .scenario import LoadedScenario

log = logging.getLogger(__name__)


@dataclass
class Child:
    name: str
    command: list[str]
    process: subprocess.Popen | None = None
    restarts: int = 0
    finished: bool = False  # exited 0, or given up on
    failed: bool = False


class Launcher:
    def __init__(self, loaded: LoadedScenario, bus: str | None, *, without: tuple[str, ...] = (),
                 duration: float | None = None, max_restarts: int = 3, restart_delay: float = 1.0,
                 keep_going: bool = False, grace: float = 5.0, time_scale: float = 1.0) -> None:
        names = [entry.name for entry in loaded.scenario.nodes]
        unknown = sorted(set(without) - set(names))
        if unknown:
            raise ConfigError(f"--without {', '.join(unknown)}: no such node in {loaded.source} "
                              f"(nodes: {', '.join(names)})")
        self.loaded = loaded
        self.max_restarts, self.restart_delay = max_restarts, restart_delay
        self.keep_going, self.grace = keep_going, grace
        self._stop = threading.Event()
        self.children = []
        for name in names:
            if name in without:
                continue
            command = [sys.executable, "-m", "wheelchair_sim.cli", "node", name,
                       "--scenario", loaded.source]
            if bus is not None:
                command += ["--bus", bus]
            if duration is not None:
                command += ["--duration", str(duration)]
            if time_scale != 1.0:
                command += ["--time-scale", str(time_scale)]
            self.children.append(Child(name, command))

    def stop(self, *_signal) -> None:
        self._stop.set()

    def _start(self, child: Child) -> None:
        child.process = subprocess.Popen(child.command, env=dict(os.environ, PYTHONUNBUFFERED="1"))
        print(f"launch: {child.name} started, pid {child.process.pid}", file=sys.stderr, flush=True)

    def run(self) -> int:
        for child in self.children:
            self._start(child)
        pending_restart: dict[str, float] = {}
        status = 0
        while not self._stop.is_set():
            for child in self.children:
                if child.finished or child.name in pending_restart:
                    continue
                code = child.process.poll()
                if code is None:
                    continue
                if code == 0:
                    child.finished = True
                    print(f"launch: {child.name} finished", file=sys.stderr, flush=True)
                elif child.restarts < self.max_restarts:
                    child.restarts += 1
                    pending_restart[child.name] = time.monotonic() + self.restart_delay
                    print(f"launch: {child.name} failed (status {code}); restart "
                          f"{child.restarts} of {self.max_restarts} in {self.restart_delay} s",
                          file=sys.stderr, flush=True)
                else:
                    child.finished = child.failed = True
                    print(f"launch: {child.name} failed (status {code}), no restarts left"
                          + ("; the others run on" if self.keep_going else "; stopping all"),
                          file=sys.stderr, flush=True)
                    if not self.keep_going:
                        status = 1
                        self._stop.set()
            for name, when in list(pending_restart.items()):
                if time.monotonic() >= when:
                    del pending_restart[name]
                    self._start(next(c for c in self.children if c.name == name))
            if all(child.finished for child in self.children) and not pending_restart:
                break
            self._stop.wait(0.05)
        shutdown = self._shutdown()
        if shutdown == 3:
            return 3
        return 1 if status or shutdown or any(child.failed for child in self.children) else 0

    def _shutdown(self) -> int:
        running = [c for c in self.children if c.process is not None and c.process.poll() is None]
        for child in running:
            child.process.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + self.grace
        killed = 0
        for child in running:
            try:
                child.process.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                child.process.kill()
                child.process.wait()
                killed += 1
                print(f"launch: {child.name} did not stop within {self.grace} s; killed",
                      file=sys.stderr, flush=True)
        if killed:
            return 3
        return 1 if any(child.process.returncode != 0 for child in running) else 0


def launch(loaded: LoadedScenario, bus: str | None, **options) -> int:
    launcher = Launcher(loaded, bus, **options)
    previous = {sig: signal.signal(sig, launcher.stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return launcher.run()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
