"""The compiled part of the Python package (trunkfes._trunkfes), built by the project's CMake:
`pip install --no-build-isolation .` configures a build of the library and the module alone (no
tests, no MPI) for the interpreter that runs pip, and puts the module into the package. The
metadata is in pyproject.toml."""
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
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release", "-DTRUNKFES_TESTS=OFF",
                     "-DTRUNKFES_MPI=OFF", "-DTRUNKFES_PYTHON=ON", f"-DPython_EXECUTABLE={sys.executable}"]
        if shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "trunkfes_python", "--parallel", jobs], check=True)
        built = sorted((build / "python" / "trunkfes").glob("_trunkfes*.so"))
        if not built:
            raise RuntimeError(f"the CMake build left no _trunkfes module in {build / 'python' / 'trunkfes'}")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], target)


# setuptools' own build folder is build-python/: build/ is the CMake build of the README.
setup(ext_modules=[Extension("trunkfes._trunkfes", sources=[])], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": "build-python"}})
