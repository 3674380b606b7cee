"""tools/install-capi: the installed C library as a C or C++ user's build finds it.

Installs into a scratch prefix, then builds the C/C++ examples of capi/examples the two ways
a user would: CMake's ``find_package(emlog_ins)`` (the C++17 example against the imported
target ``emlog_ins::emlog_ins``, the C example against ``emlog_ins::emlog_ins_static``) and
``pkg-config --cflags --libs emlog_ins`` (the C example, shared). Each runs over 60 s of a
simulated scenario and prints the same solution, bit for bit, as the C example linked in the
source tree with ``target/release/libemlog_ins.a``. cmake and pkg-config are installed by
.ci/run; without them the tests are skipped, except under CI."""

from __future__ import annotations

import csv
import ctypes
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from elftools.elf.dynamic import DynamicSection
from elftools.elf.elffile import ELFFile
from helpers import ROOT, TARGET, Scenario, run

EXAMPLES = ROOT / "capi" / "examples"
HEADER = ROOT / "capi" / "include" / "emlog_ins.h"
STRICT = ["-Wall", "-Wextra", "-pedantic", "-Werror"]
#: The columns of the examples' input CSV (capi/examples/paper.c, EXPECTED_HEADER).
COLUMNS = [
    "time", "dt", "imu.gyro_x", "imu.gyro_y", "imu.gyro_z", "imu.accel_x", "imu.accel_y",
    "imu.accel_z", "log.speed", "log.valid",
]  # fmt: skip
T_END = "60"


def tool(name: str) -> str:
    path = shutil.which(name)
    if path is None:
        if os.environ.get("CI"):
            pytest.fail(f"{name} is missing (.ci/run installs it)")
        pytest.skip(f"{name} is missing")
    return path


def api_version() -> int:
    m = re.search(r"^#define EMLOG_INS_API_VERSION (\d+)$", HEADER.read_text(), re.M)
    assert m, "no EMLOG_INS_API_VERSION in the header"
    return int(m.group(1))


def crate_version() -> str:
    pkgid = run(["cargo", "pkgid", "-p", "emlog-ins"], capture_output=True, text=True).stdout.strip()
    return re.split(r"[#@]", pkgid)[-1]


@pytest.fixture(scope="module")
def prefix(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("capi-prefix") / "usr"
    run([ROOT / "tools" / "install-capi", p], stdout=subprocess.DEVNULL)
    return p


@pytest.fixture(scope="module")
def example_inputs(short_scenario: Scenario, tmp_path_factory) -> tuple[Path, Path]:
    """The short scenario as the examples read it: their ten CSV columns and a parameter file."""
    d = tmp_path_factory.mktemp("capi-inputs")
    with (short_scenario.dir / "inputs.csv").open(newline="") as f, (d / "inputs.csv").open("w", newline="") as g:
        w = csv.writer(g, lineterminator="\n")
        w.writerow(COLUMNS)
        for row in csv.DictReader(f):
            w.writerow([row[c] for c in COLUMNS])
    (d / "params.txt").write_text("".join(f"{k} {v!r}\n" for k, v in short_scenario.params.items()))
    return d / "inputs.csv", d / "params.txt"


def solve(exe: Path, inputs: tuple[Path, Path]) -> str:
    """The example's printed solution at T_END, run without any LD_LIBRARY_PATH (a shared build
    finds its library through its run path, as a user's program would)."""
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    out = subprocess.run([exe, *inputs, T_END], check=True, capture_output=True, text=True, env=env).stdout
    assert out.startswith(f"time {T_END}\n"), out[:200]
    return out


@pytest.fixture(scope="module")
def reference(example_inputs, tmp_path_factory) -> str:
    """The C example linked in the source tree with the release build's static library."""
    run(["cargo", "build", "--release", "--quiet", "-p", "emlog-ins"])
    exe = tmp_path_factory.mktemp("capi-ref") / "paper"
    run([tool("cc"), "-std=c99", *STRICT, "-I", HEADER.parent, EXAMPLES / "paper.c",
         TARGET / "release" / "libemlog_ins.a", "-lpthread", "-ldl", "-lm", "-o", exe])  # fmt: skip
    return solve(exe, example_inputs)


def needed(exe: Path) -> list[str]:
    with exe.open("rb") as f:
        dyn = next(s for s in ELFFile(f).iter_sections() if isinstance(s, DynamicSection))
        return [t.needed for t in dyn.iter_tags() if t.entry.d_tag == "DT_NEEDED"]


def test_the_prefix_holds_header_libraries_links_and_package_files(prefix):
    api, version = api_version(), crate_version()
    lib = prefix / "lib"
    real = lib / f"libemlog_ins.so.{api}.{version}"
    assert (prefix / "include" / "emlog_ins.h").read_bytes() == HEADER.read_bytes()
    assert real.is_file() and not real.is_symlink()
    assert os.readlink(lib / f"libemlog_ins.so.{api}") == real.name
    assert os.readlink(lib / "libemlog_ins.so") == f"libemlog_ins.so.{api}"
    with real.open("rb") as f:
        dyn = next(s for s in ELFFile(f).iter_sections() if isinstance(s, DynamicSection))
        assert [t.soname for t in dyn.iter_tags() if t.entry.d_tag == "DT_SONAME"] == [f"libemlog_ins.so.{api}"]
    loaded = ctypes.CDLL(str(lib / f"libemlog_ins.so.{api}"))
    loaded.emlog_ins_version_string.restype = ctypes.c_char_p
    assert loaded.emlog_ins_version_string().decode() == version
    assert (lib / "libemlog_ins.a").stat().st_size > 0
    for f in ("pkgconfig/emlog_ins.pc", "cmake/emlog_ins/emlog_insConfig.cmake",
              "cmake/emlog_ins/emlog_insConfigVersion.cmake"):  # fmt: skip
        text = (lib / f).read_text()
        assert "@" not in text.replace("${", ""), f"{f}: unfilled template placeholder"


def test_pkg_config_builds_a_c_program_against_the_shared_library(prefix, example_inputs, reference, tmp_path):
    pkg_config = tool("pkg-config")
    env = {**os.environ, "PKG_CONFIG_PATH": str(prefix / "lib" / "pkgconfig")}

    def pc(*args: str) -> list[str]:
        out = subprocess.run([pkg_config, *args, "emlog_ins"], check=True, capture_output=True, text=True, env=env)
        return out.stdout.split()

    assert pc("--modversion") == [crate_version()]
    assert pc("--variable=api_version") == [str(api_version())]
    libdir = Path(pc("--variable=libdir")[0]).resolve()
    assert libdir == (prefix / "lib").resolve()
    exe = tmp_path / "paper-pkg-config"
    run([tool("cc"), "-std=c99", *STRICT, EXAMPLES / "paper.c", *pc("--cflags", "--libs"),
         f"-Wl,-rpath,{libdir}", "-o", exe])  # fmt: skip
    assert f"libemlog_ins.so.{api_version()}" in needed(exe)
    assert solve(exe, example_inputs) == reference


def test_cmake_find_package_builds_the_cpp17_and_c_examples(prefix, example_inputs, reference, tmp_path):
    cmake = tool("cmake")
    build = tmp_path / "build"
    flags = " ".join(STRICT)
    run([cmake, "-S", EXAMPLES, "-B", build, f"-DCMAKE_PREFIX_PATH={prefix}", f"-DCMAKE_C_FLAGS={flags}",
         f"-DCMAKE_CXX_FLAGS={flags}"], stdout=subprocess.DEVNULL)  # fmt: skip
    run([cmake, "--build", build], stdout=subprocess.DEVNULL)
    cpp, c_static = build / "paper_cpp", build / "paper_c_static"
    assert f"libemlog_ins.so.{api_version()}" in needed(cpp)
    assert not any(n.startswith("libemlog_ins") for n in needed(c_static))
    assert solve(cpp, example_inputs) == reference
    assert solve(c_static, example_inputs) == reference


@pytest.mark.parametrize(
    ("requested", "found"),
    [("", True), ("0.1", True), ("0.1.0", True), ("0.1.0 EXACT", True), ("0.2", False), ("1.0", False),
     ("0.0.5", False), ("0.0.9 EXACT", False)],
)  # fmt: skip
def test_cmake_package_version_rules(prefix, tmp_path, requested, found):
    """The version file: the library's version, compatible as in Cargo (0.1 accepts 0.1.z)."""
    version = crate_version()
    assert version.startswith("0.1."), f"update the cases of this test for version {version}"
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(probe LANGUAGES NONE)\n"
        f"find_package(emlog_ins {requested} REQUIRED)\n"
        'message(STATUS "emlog_ins ${emlog_ins_VERSION} API ${emlog_ins_API_VERSION}")\n'
    )
    r = subprocess.run([tool("cmake"), "-S", tmp_path, "-B", tmp_path / "b", f"-DCMAKE_PREFIX_PATH={prefix}"],
                       capture_output=True, text=True)  # fmt: skip
    assert (r.returncode == 0) == found, r.stdout + r.stderr
    if found:
        assert f"emlog_ins {version} API {api_version()}" in r.stdout


def test_the_installed_tree_can_be_moved(prefix, tmp_path):
    moved = tmp_path / "elsewhere"
    shutil.copytree(prefix, moved, symlinks=True)
    env = {**os.environ, "PKG_CONFIG_PATH": str(moved / "lib" / "pkgconfig")}
    cflags = subprocess.run([tool("pkg-config"), "--cflags", "emlog_ins"], check=True, capture_output=True,
                            text=True, env=env).stdout.split()  # fmt: skip
    assert [Path(f[2:]).resolve() for f in cflags] == [(moved / "include").resolve()]
