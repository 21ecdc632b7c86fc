"""Build hook: ship the top-level ``urdf/`` and ``configs/`` inside the wheel.

Everything else about the package lives in ``setup.cfg``. The data folders stay at the top of
the repository (where users look for them) and are copied to ``wheelchair_sim/data/`` at build
time, so a non-editable install finds them (see ``wheelchair_sim.resources``).
"""
import os

from setuptools import setup
from setuptools.command.build_py import build_py as _build_py

DATA_FOLDERS = ("urdf", "configs")


class build_py(_build_py):
    def run(self):
        super().run()
        for name in DATA_FOLDERS:
            self.copy_tree(name, os.path.join(self.build_lib, "wheelchair_sim", "data", name))


setup(cmdclass={"build_py": build_py})
