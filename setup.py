"""`pip install .` of the Python module rewardc: the extension rewardc._rewardc built by CMake.

The metadata is in pyproject.toml; this file only teaches build_ext to build the extension with
the project's own CMake build (the module links the compiler's static libraries, which only
CMake knows how to build) and to put it beside the package's .py, .pyi and py.typed files,
which build_py copies from python/rewardc.

From scratch, the source tree is configured into setuptools' build_temp (under build-pip/),
Ninja, -O2 with assertions kept as scripts/configure.sh builds, for the interpreter running
pip, and only the target rewardc_python is built, without tests, benchmarks or experiments:
several minutes on two cores. REWARDC_CMAKE_BUILD_DIR=DIR reuses a tree configured already
from this source tree (build/, made by scripts/configure.sh): `cmake --build DIR --target
rewardc_python`, then the same copy.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.errors import ExecError, SetupError

ROOT = pathlib.Path(__file__).resolve().parent
# setuptools' own build and egg-info directories: not build/ (scripts/configure.sh's CMake
# tree) and not beside the sources; /build*/ is in .gitignore.
BUILD_BASE = "build-pip"


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


def cache_entry(build_dir, name):
    """A variable of a configured CMake tree (CMakeCache.txt), or None."""
    pattern = re.compile(rf"^{re.escape(name)}:[A-Z]+=(.*)$")
    with open(build_dir / "CMakeCache.txt", encoding="utf-8") as cache:
        for line in cache:
            found = pattern.match(line.rstrip("\n"))
            if found:
                return found.group(1)
    return None


def run(command, what):
    print(" ".join(map(str, command)), flush=True)
    try:
        subprocess.run([str(c) for c in command], check=True)
    except FileNotFoundError:
        raise ExecError(f"rewardc: {what}: {command[0]} not found (scripts/install_deps.sh "
                        "installs the Debian packages the build needs)") from None
    except subprocess.CalledProcessError as e:
        raise ExecError(f"rewardc: {what} failed (exit status {e.returncode}); "
                        "its output is above") from None


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        reused = os.environ.get("REWARDC_CMAKE_BUILD_DIR")
        if reused:
            build_dir = pathlib.Path(reused).resolve()
            self.check_reused(build_dir)
        else:
            build_dir = pathlib.Path(self.build_temp).resolve() / "cmake"
            self.configure(build_dir)
        command = ["cmake", "--build", build_dir, "--target", "rewardc_python"]
        if self.parallel:
            command += ["-j", str(self.parallel)]
        run(command, "building the extension")

        # The build names the extension for the interpreter it was configured with; another
        # one (another Python version) would not import it, so say so here rather than at
        # import time.
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built_dir = build_dir / "python" / "rewardc"
        built = built_dir / f"_rewardc{suffix}"
        if not built.is_file():
            others = sorted(p.name for p in built_dir.glob("_rewardc*"))
            raise SetupError(
                f"rewardc: {build_dir} built {', '.join(others) or 'no extension'}, not "
                f"_rewardc{suffix} for {sys.executable}: configure it for this interpreter "
                f"(-DPython_EXECUTABLE={sys.executable}) or unset REWARDC_CMAKE_BUILD_DIR")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)

    def check_reused(self, build_dir):
        if not (build_dir / "CMakeCache.txt").is_file():
            raise SetupError(f"rewardc: REWARDC_CMAKE_BUILD_DIR={build_dir} is not a "
                             "configured CMake build tree (no CMakeCache.txt)")
        # The package's .py files come from this source tree: a tree built from another
        # checkout would pair them with another version's extension.
        source = cache_entry(build_dir, "rewardc_SOURCE_DIR")
        if source is None or pathlib.Path(source).resolve() != ROOT:
            raise SetupError(f"rewardc: REWARDC_CMAKE_BUILD_DIR={build_dir} was configured "
                             f"from {source}, not from {ROOT}")
        if cache_entry(build_dir, "REWARDC_BUILD_PYTHON") == "OFF":
            raise SetupError(f"rewardc: REWARDC_CMAKE_BUILD_DIR={build_dir} was configured "
                             "with -DREWARDC_BUILD_PYTHON=OFF")

    def configure(self, build_dir):
        if shutil.which("ninja") is None:
            raise ExecError("rewardc: ninja not found (Debian's ninja-build; "
                            "scripts/install_deps.sh installs it)")
        build_dir.mkdir(parents=True, exist_ok=True)
        run([
            "cmake", "-S", ROOT, "-B", build_dir, "-G", "Ninja",
            "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
            "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2",
            f"-DPython_EXECUTABLE={sys.executable}",
            "-DREWARDC_BUILD_PYTHON=ON",
            # The module only: none of the tests, benchmarks or experiments are configured.
            "-DREWARDC_BUILD_TESTS=OFF",
            "-DREWARDC_BUILD_PACKAGE_TESTS=OFF",
            "-DREWARDC_UNIT_TESTS=OFF",
            "-DREWARDC_GENERATED_AGENT_TESTS=OFF",
            "-DREWARDC_DOCS_TESTS=OFF",
            "-DREWARDC_BUILD_BENCH=OFF",
            "-DREWARDC_BUILD_EXPERIMENTS=OFF",
            "-DREWARDC_FUZZ=OFF",
        ], "configuring the build (cmake)")


# With --no-build-isolation pip builds with the environment's own setuptools and wheel; a plain
# virtual environment has no wheel (nor numpy), and setuptools would only say "invalid command
# 'bdist_wheel'".
try:
    import wheel  # noqa: F401
except ImportError:
    sys.exit(f"rewardc: {sys.executable} has no 'wheel' package, which building with "
             "--no-build-isolation needs: make the virtual environment with "
             "--system-site-packages (Debian's python3-wheel and python3-numpy), or install "
             "wheel and numpy into it (README, docs/python.md)")

os.makedirs(ROOT / BUILD_BASE, exist_ok=True)
setup(
    ext_modules=[CMakeExtension("rewardc._rewardc")],
    cmdclass={"build_ext": CMakeBuild},
    options={
        "build": {"build_base": BUILD_BASE},
        "egg_info": {"egg_base": BUILD_BASE},
    },
)
