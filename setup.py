"""Builds the native module sideslip._sideslip with the project's CMake (target
_sideslip, -DSIDESLIP_BUILD_PYTHON=ON) and installs it with python/sideslip.
Metadata lives in pyproject.toml; see docs/python.md."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(self.build_temp).resolve() / "cmake"
        build.mkdir(parents=True, exist_ok=True)
        gen = ["-G", "Ninja"] if shutil.which("ninja") else []
        subprocess.run(
            ["cmake", "-S", str(ROOT), "-B", str(build), *gen, "-DCMAKE_BUILD_TYPE=Release",
             "-DSIDESLIP_BUILD_PYTHON=ON", "-DSIDESLIP_BUILD_TESTS=OFF",
             f"-DPython_EXECUTABLE={sys.executable}"],
            check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.run(["cmake", "--build", str(build), "--target", "_sideslip", "-j", jobs],
                       check=True)
        built = next((build / "python" / "sideslip").glob("_sideslip*.so"))
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, dest)


setup(
    package_dir={"": "python"},
    packages=["sideslip"],
    package_data={"sideslip": ["py.typed", "*.pyi"]},
    ext_modules=[Extension("sideslip._sideslip", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
