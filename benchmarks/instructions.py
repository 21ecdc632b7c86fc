"""What the benchmark scripts share for ``--instructions``: machine instructions per phase of one
process, counted by valgrind's callgrind, which a busy machine does not move.

A benchmark's wall and processor times spread widely on a shared machine (other processes take
its core and its caches); the instructions a phase executes depend only on the code and its
inputs. With ``--instructions`` a benchmark runs itself again under callgrind
(:func:`rerun_counted`): its phases, each ended by :func:`mark`, are counted one by one in that
one process, the baseline beside the work as in a timed round. Instructions are not seconds
(a cache miss costs more than an addition, and Python's interpreter loop has a lower
instructions-per-cycle than Bullet's numerics), so the counts complement the timed rounds, they
do not replace them.

How: callgrind's ``--dump-before`` writes the counts so far to a new file whenever a chosen C
function is entered; the marker is ``pybullet.getAPIVersion``, which nothing in this project
calls, so each :func:`mark` ends a phase and nothing else does. valgrind is Debian's package
``valgrind`` (``apt install valgrind``); a run under it is about 50 times slower.
"""
from __future__ import annotations

import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

#: set in the counted process: the benchmark runs its counted phases instead of its rounds
COUNTED = "WHEELCHAIR_SIM_COUNTING_INSTRUCTIONS"
_MARKER = "pybullet_getAPIVersion"  # the C function behind pybullet.getAPIVersion
_PHASE_LINE = "COUNTED PHASES: "  # the counted process's last line: its phases' names, as JSON
_PHASES: list[str] = []  # the phases the counted process has marked, in order


def counting() -> bool:
    """Whether this process is the one :func:`rerun_counted` started under callgrind."""
    return os.environ.get(COUNTED) == "1"


def mark(phase: str) -> None:
    """End ``phase``, the phase running now (the first mark ends the set-up, which is not
    counted as a phase: mark it ``"set-up"``)."""
    import pybullet
    pybullet.getAPIVersion()
    _PHASES.append(phase)


def phases_done() -> None:
    """Tell :func:`rerun_counted` the phases' names (the counted process's last step)."""
    print(_PHASE_LINE + json.dumps(_PHASES[1:]), flush=True)



def rerun_counted(argv: list[str]) -> dict[str, int]:
    """Instructions of each phase of ``python argv`` run under callgrind with :data:`COUNTED`
    set, by phase name in order: the counted process calls :func:`mark` at the end of its set-up
    and of each phase, then :func:`phases_done`."""
    if shutil.which("valgrind") is None:
        raise SystemExit("--instructions needs valgrind (Debian: apt install valgrind)")
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "callgrind.out")
        command = ["valgrind", "--tool=callgrind", f"--dump-before={_MARKER}",
                   f"--callgrind-out-file={out}", sys.executable, *argv]
        done = subprocess.run(command, env={**os.environ, COUNTED: "1"},
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            raise SystemExit(f"the counted run failed ({done.returncode}):\n{done.stderr[-2000:]}")
        # the dumps: out.1, out.2, … at each marker (the first ends the set-up), then out itself
        # at the end (what follows the last marker)
        parts = sorted(glob.glob(out + ".*"), key=lambda name: int(name.rsplit(".", 1)[1]))
        counts = [_total(name) for name in parts]
    named = [line[len(_PHASE_LINE):] for line in done.stdout.splitlines()
             if line.startswith(_PHASE_LINE)]
    phases = json.loads(named[-1]) if named else []
    if len(counts) != len(phases) + 1:
        raise SystemExit(f"the counted run marked {len(counts) - 1} phases and named {len(phases)}")
    return dict(zip(phases, counts[1:]))


def _total(dump: str) -> int:
    """The instructions (event ``Ir``) a callgrind dump counted."""
    with open(dump, encoding="utf-8", errors="replace") as lines:
        for line in lines:
            if line.startswith(("summary:", "totals:")):
                return int(line.split()[1])
    raise SystemExit(f"{dump} holds no summary line")
