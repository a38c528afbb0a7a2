"""The PEP 517 build backend of the ramppi Python package (pyproject.toml): drives the
project's CMake and packs the result as a wheel. Needs nothing from a package index: no
setuptools, no wheel, no scikit-build (plain Python and cmake), so

    python3 -m venv --system-site-packages .venv     # numpy (and pandas) from Debian
    .venv/bin/python -m pip install .

works offline. The wheel holds ramppi/ with _core (RPATH $ORIGIN/lib), ramppi/lib (libramppi,
libramppi_sim, libramppi_study, and libramppi_cuda where the CUDA backend is built) and
ramppi/plugins (the shipped plugins), all installed by CMake's component python_wheel.

Settings (pip install --config-settings KEY=VALUE, or the environment):
    build-dir   the CMake build folder (RAMPPI_BUILD_DIR; default <source>/build-pip, kept so
                that a second install builds incrementally); an existing configured build
                tree (e.g. build/) is built as it is configured
    cmake-args  more arguments for the first configure, space-separated (RAMPPI_CMAKE_ARGS,
                e.g. -DRAMPPI_CUDA=OFF)
    jobs        parallel build jobs (CMAKE_BUILD_PARALLEL_LEVEL; default all cores)
"""

import base64
import hashlib
import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

__all__ = ["build_wheel", "build_editable", "get_requires_for_build_wheel",
           "get_requires_for_build_editable", "prepare_metadata_for_build_wheel",
           "prepare_metadata_for_build_editable"]


def _version():
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"project\(\s*ramppi\s+VERSION\s+([0-9][0-9.]*)", text)
    if not m:
        raise RuntimeError("CMakeLists.txt: no project(ramppi VERSION x.y.z)")
    return m.group(1)


def _project():
    try:
        import tomllib
        with open(ROOT / "pyproject.toml", "rb") as f:
            return tomllib.load(f).get("project", {})
    except ImportError:  # pragma: no cover - Python < 3.11
        return {}


def _tag():
    impl = f"cp{sys.version_info.major}{sys.version_info.minor}"
    abi = impl + (sys.abiflags if hasattr(sys, "abiflags") else "")
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return f"{impl}-{abi}-{plat}"


def _setting(settings, key, env, default=None):
    settings = settings or {}
    v = settings.get(key, settings.get("--" + key))
    if isinstance(v, list):
        v = v[-1]
    if v is None:
        v = os.environ.get(env)
    return v if v not in (None, "") else default


def _log(msg):
    print(f"ramppi_build: {msg}", file=sys.stderr, flush=True)


def _run(cmd):
    _log(" ".join(shlex.quote(str(c)) for c in cmd))
    subprocess.check_call([str(c) for c in cmd], stdout=sys.stderr)


def _cache_value(build, key):
    cache = build / "CMakeCache.txt"
    if not cache.is_file():
        return None
    for line in cache.read_text(errors="replace").splitlines():
        if line.startswith(key + ":"):
            return line.split("=", 1)[1]
    return None


def _same_python(exe):
    """Whether `exe` builds extensions this interpreter imports (the same EXT_SUFFIX)."""
    try:
        out = subprocess.check_output(
            [exe, "-c", "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))"], text=True)
    except (OSError, subprocess.CalledProcessError):
        return False
    return out.strip() == sysconfig.get_config_var("EXT_SUFFIX")


def _build(settings):
    """Configures (where needed) and builds; returns the build folder."""
    build = Path(_setting(settings, "build-dir", "RAMPPI_BUILD_DIR", ROOT / "build-pip")).resolve()
    jobs = _setting(settings, "jobs", "CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
    extra = shlex.split(_setting(settings, "cmake-args", "RAMPPI_CMAKE_ARGS", ""))
    if shutil.which("cmake") is None:
        raise RuntimeError("cmake is not installed: run tools/install_deps.sh (Debian's cmake)")
    configured = (build / "CMakeCache.txt").is_file()
    python = _cache_value(build, "Python_EXECUTABLE")
    args = ["cmake", "-S", ROOT, "-B", build]
    if not configured:
        args += ["-DCMAKE_BUILD_TYPE=Release", "-DRAMPPI_PYTHON=ON", "-DRAMPPI_BUILD_TESTS=OFF",
                 f"-DPython_EXECUTABLE={sys.executable}"] + extra
        _run(args)
    elif not (build / "python" / "CMakeFiles").is_dir() or not python or not _same_python(python):
        # A build tree without the package, or for another Python: add it, for this one.
        _run(args + ["-DRAMPPI_PYTHON=ON", f"-DPython_EXECUTABLE={sys.executable}"] + extra)
    targets = ["ramppi_python", "ramppi_plugins"]
    if (build / "framework" / "cuda" / "CMakeFiles").is_dir():
        targets.append("ramppi_cuda")
    _run(["cmake", "--build", build, "-j", jobs, "--target"] + targets)
    return build


def _stage(build, into):
    _run(["cmake", "--install", build, "--component", "python_wheel", "--prefix", into])
    pkg = Path(into) / "ramppi"
    if not any(pkg.glob("_core*.so")):
        raise RuntimeError(f"{build}: the install has no ramppi/_core module (configure with "
                           f"-DRAMPPI_PYTHON=ON and pybind11-dev installed)")
    return pkg


def _metadata():
    p = _project()
    lines = ["Metadata-Version: 2.1", "Name: ramppi", f"Version: {_version()}",
             f"Summary: {p.get('description', 'Risk-aware MPPI (RA-MPPI) with run-time plugins')}",
             f"Requires-Python: {p.get('requires-python', '>=3.11')}"]
    if p.get("license"):
        lic = p["license"]
        lines.append(f"License: {lic.get('text', lic) if isinstance(lic, dict) else lic}")
    for d in p.get("dependencies", []):
        lines.append(f"Requires-Dist: {d}")
    for extra, deps in p.get("optional-dependencies", {}).items():
        lines.append(f"Provides-Extra: {extra}")
        for d in deps:
            lines.append(f'Requires-Dist: {d}; extra == "{extra}"')
    readme = ROOT / "docs" / "python.md"
    body = readme.read_text() if readme.is_file() else ""
    if body:
        lines.append("Description-Content-Type: text/markdown")
    return "\n".join(lines) + "\n\n" + body


def _dist_info():
    return f"ramppi-{_version()}.dist-info"


def _write_dist_info(into):
    d = Path(into) / _dist_info()
    d.mkdir(parents=True, exist_ok=True)
    (d / "METADATA").write_text(_metadata())
    (d / "WHEEL").write_text(f"Wheel-Version: 1.0\nGenerator: ramppi_build\n"
                             f"Root-Is-Purelib: false\nTag: {_tag()}\n")
    (d / "top_level.txt").write_text("ramppi\n")
    return d.name


class _Wheel:
    def __init__(self, path):
        self.zip = zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED)
        self.records = []

    def add(self, arcname, data, mode=0o644):
        info = zipfile.ZipInfo(arcname, date_time=(2020, 1, 1, 0, 0, 0))
        info.external_attr = (0o100000 | mode) << 16
        info.compress_type = zipfile.ZIP_DEFLATED
        self.zip.writestr(info, data)
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        self.records.append(f"{arcname},sha256={digest},{len(data)}")

    def add_tree(self, folder, prefix):
        """Every file under folder; a symlink as a copy of its target (a wheel has no
        links), and a library that a link names only under the link's name."""
        folder = Path(folder)
        targets = {p.resolve() for p in folder.rglob("*") if p.is_symlink()}
        for p in sorted(folder.rglob("*")):
            if p.is_dir() or "__pycache__" in p.parts:
                continue
            if not p.is_symlink() and p.resolve() in targets:
                continue
            rel = p.relative_to(folder).as_posix()
            mode = 0o755 if ".so" in p.name else 0o644
            self.add(f"{prefix}/{rel}", p.read_bytes(), mode)

    def close(self, dist_info):
        rec = f"{dist_info}/RECORD"
        self.records.append(f"{rec},,")
        self.zip.writestr(zipfile.ZipInfo(rec, date_time=(2020, 1, 1, 0, 0, 0)),
                          "\n".join(self.records) + "\n")
        self.zip.close()


def _wheel_name():
    return f"ramppi-{_version()}-{_tag()}.whl"


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_editable(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    return _write_dist_info(metadata_directory)


prepare_metadata_for_build_editable = prepare_metadata_for_build_wheel


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    build = _build(config_settings)
    name = _wheel_name()
    with tempfile.TemporaryDirectory(prefix="ramppi-wheel-") as tmp:
        pkg = _stage(build, Path(tmp) / "stage")
        dist = _write_dist_info(Path(tmp) / "meta")
        w = _Wheel(Path(wheel_directory) / name)
        w.add_tree(pkg, "ramppi")
        w.add_tree(Path(tmp) / "meta" / dist, dist)
        w.close(dist)
    _log(f"wrote {Path(wheel_directory) / name}")
    return name


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    """An editable install: a .pth that puts <build>/python on sys.path (the package as the
    build tree has it: rebuild with cmake --build to pick up changes)."""
    build = _build(config_settings)
    name = _wheel_name()
    with tempfile.TemporaryDirectory(prefix="ramppi-wheel-") as tmp:
        dist = _write_dist_info(Path(tmp) / "meta")
        w = _Wheel(Path(wheel_directory) / name)
        w.add("ramppi_editable.pth", (str(build / "python") + "\n").encode())
        w.add_tree(Path(tmp) / "meta" / dist, dist)
        w.close(dist)
    return name
