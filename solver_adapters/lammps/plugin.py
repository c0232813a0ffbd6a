"""Build and locate the PipeBench LAMMPS SPH plugin (C++ under `plugin/`).

`build()` configures and compiles it with CMake against the LAMMPS PyPI wheel in this
interpreter's environment, into `build/lammps-plugin/` at the repository root, and rebuilds only
when a source file changed (a hash of the sources is kept next to the library). `plugin_path()`
is the library that an SPH input loads with an explicit `plugin load` line; inputs without SPH
never load it.

The library is compiled for the build host's CPU (-march=native); `PIPEBENCH_SPH_GENERIC=1` in the
environment builds the generic x86-64 library instead (for a build directory shared by
machines with different CPUs). The choice is part of the sources hash, so switching rebuilds.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

SOURCE_DIR = Path(__file__).resolve().parent / "plugin"
ROOT = SOURCE_DIR.parents[2]
BUILD_DIR = ROOT / "build" / "lammps-plugin"
LIBRARY_NAME = "sphwendlandplugin.so"
STAMP_NAME = "sources.sha256"
LOG_NAME = "build.log"


def plugin_path(build_dir: Path = BUILD_DIR) -> Path:
    """The built plugin library (it may not exist yet: call `build()`)."""
    return Path(build_dir) / LIBRARY_NAME


def native() -> bool:
    """Whether the build is for this host's CPU (see the module docstring)."""
    return os.environ.get("PIPEBENCH_SPH_GENERIC", "0") in ("", "0")


def sources_hash() -> str:
    """SHA-256 over the names and contents of every source and the CMake file, and the target."""
    digest = hashlib.sha256(b"native" if native() else b"generic")
    for path in sorted(SOURCE_DIR.iterdir()):
        if path.suffix in {".cpp", ".h"} or path.name == "CMakeLists.txt":
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def wheel_dir() -> Path:
    """The installed `lammps` package, which carries the headers and the CMake package."""
    import lammps

    return Path(lammps.__file__).resolve().parent


def build(force: bool = False, build_dir: Path = BUILD_DIR) -> Path:
    """Configure and compile the plugin if missing or stale; return the library path.

    The compiler output of the last build is kept in build_dir/build.log.
    """
    build_dir = Path(build_dir)
    wanted = sources_hash()
    library, stamp = plugin_path(build_dir), build_dir / STAMP_NAME
    if not force and library.exists() and stamp.exists() and stamp.read_text().strip() == wanted:
        return library
    build_dir.mkdir(parents=True, exist_ok=True)
    prefix = Path(sys.prefix)
    configure = ["cmake", "-S", str(SOURCE_DIR), "-B", str(build_dir),
                 f"-DLAMMPS_WHEEL_DIR={wheel_dir()}", f"-DMPI_HOME={prefix}",
                 "-DCMAKE_BUILD_TYPE=Release", f"-DPIPEBENCH_NATIVE={'ON' if native() else 'OFF'}"]
    jobs = str(max(1, min(2, os.cpu_count() or 1)))
    compile_ = ["cmake", "--build", str(build_dir), "-j", jobs]
    if force:
        compile_.append("--clean-first")
    log = []
    for argv in (configure, compile_):
        done = subprocess.run(argv, capture_output=True, text=True)
        log.append(f"$ {' '.join(argv)}\n{done.stdout}{done.stderr}")
        if done.returncode != 0:
            (build_dir / LOG_NAME).write_text("".join(log))
            raise RuntimeError(f"{' '.join(argv)} failed:\n{done.stdout[-4000:]}\n{done.stderr[-4000:]}")
    (build_dir / LOG_NAME).write_text("".join(log))
    stamp.write_text(wanted + "\n")
    return library


if __name__ == "__main__":
    print(build(force="--force" in sys.argv[1:]))
