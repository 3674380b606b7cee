"""The shipped binaries (tools/build-dist, packaged by tools/build-fmu and installed by
tools/install-capi): the FMU's EmLogIns.so in both archives and the C library's
libemlog_ins.so load on every Linux with glibc 2.17 or later, are stripped, depend on the C
runtime only, and the C library carries its SONAME. Read with pyelftools."""

from __future__ import annotations

import ctypes
import io
import re
import zipfile
from pathlib import Path

import pytest
from elftools.elf.dynamic import DynamicSection
from elftools.elf.elffile import ELFFile
from elftools.elf.gnuversions import GNUVerNeedSection
from helpers import TARGET, built_fmu

#: The oldest glibc the binaries must load on (RHEL/CentOS 7; Rust's own baseline).
GLIBC_BASELINE = (2, 17)

#: The libraries a shipped binary may need: the C runtime and the unwinder.
C_RUNTIME = {
    "libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1", "libutil.so.1",
    "ld-linux-x86-64.so.2", "libgcc_s.so.1",
}  # fmt: skip

#: Where tools/build-dist writes the shipped binaries.
DIST = TARGET / "x86_64-unknown-linux-gnu" / "dist"

#: The shipped binaries: how to get each one's bytes.
BINARIES = {
    "FMI 2.0 FMU binaries/linux64/EmLogIns.so": ("fmu2", "binaries/linux64/EmLogIns.so"),
    "FMI 3.0 FMU binaries/x86_64-linux/EmLogIns.so": ("fmu3", "binaries/x86_64-linux/EmLogIns.so"),
    "C library libemlog_ins.so": ("dist", "libemlog_ins.so"),
}


def read_binary(where: str, name: str) -> bytes:
    built_fmu()  # tools/build-fmu runs tools/build-dist, which builds both libraries
    if where == "dist":
        return (DIST / name).read_bytes()
    archive = TARGET / "fmu" / ("EmLogIns.fmu" if where == "fmu2" else "fmi3/EmLogIns.fmu")
    with zipfile.ZipFile(archive) as zf:
        return zf.read(name)


@pytest.fixture(scope="module", params=list(BINARIES))
def elf(request) -> ELFFile:
    data = read_binary(*BINARIES[request.param])
    return ELFFile(io.BytesIO(data))


def dynamic_tags(elf: ELFFile, tag: str) -> list[str]:
    dyn = next(s for s in elf.iter_sections() if isinstance(s, DynamicSection))
    attr = {"DT_NEEDED": "needed", "DT_SONAME": "soname"}[tag]
    return [getattr(t, attr) for t in dyn.iter_tags() if t.entry.d_tag == tag]


def needed_versions(elf: ELFFile) -> dict[str, set[str]]:
    """The symbol versions the binary needs, by library (its .gnu.version_r)."""
    out: dict[str, set[str]] = {}
    for section in elf.iter_sections():
        if isinstance(section, GNUVerNeedSection):
            for verneed, auxiliaries in section.iter_versions():
                out.setdefault(verneed.name, set()).update(a.name for a in auxiliaries)
    return out


def glibc_version(name: str) -> tuple[int, ...] | None:
    m = re.fullmatch(r"GLIBC_(\d+(?:\.\d+)*)", name)
    return tuple(int(x) for x in m.group(1).split(".")) if m else None


def test_needs_no_glibc_symbol_version_above_2_17(elf):
    versions = needed_versions(elf)
    glibc = {v: glibc_version(v) for vs in versions.values() for v in vs if glibc_version(v)}
    assert glibc, f"no GLIBC_* symbol versions found: {versions}"
    too_new = sorted(v for v, n in glibc.items() if n > GLIBC_BASELINE)
    assert not too_new, f"needs {too_new}: does not load on glibc {'.'.join(map(str, GLIBC_BASELINE))}"
    # Nothing but the GLIBC_* versions of the C runtime and the unwinder's GCC_* ones.
    other = {v for vs in versions.values() for v in vs if v not in glibc and not v.startswith("GCC_")}
    assert not other, other


def test_depends_on_the_c_runtime_only(elf):
    needed = set(dynamic_tags(elf, "DT_NEEDED"))
    assert "libc.so.6" in needed
    assert needed <= C_RUNTIME, needed - C_RUNTIME


def test_is_stripped(elf):
    names = [s.name for s in elf.iter_sections()]
    assert ".symtab" not in names, "not stripped: has a static symbol table"
    debug = [n for n in names if n.startswith((".debug", ".zdebug"))]
    assert not debug, f"has debug info: {debug}"


def test_the_fmus_ship_the_dist_build():
    """Both archives hold the binary of tools/build-dist, byte for byte."""
    dist = read_binary("dist", "libemlog_ins_fmu.so")
    assert read_binary("fmu2", "binaries/linux64/EmLogIns.so") == dist
    assert read_binary("fmu3", "binaries/x86_64-linux/EmLogIns.so") == dist


def test_c_library_soname_is_its_api_version():
    path = DIST / "libemlog_ins.so"
    lib = ctypes.CDLL(str(path))
    lib.emlog_ins_api_version.restype = ctypes.c_uint32
    api = lib.emlog_ins_api_version()
    header = (Path(__file__).resolve().parents[2] / "capi" / "include" / "emlog_ins.h").read_text()
    assert f"#define EMLOG_INS_API_VERSION {api}\n" in header
    with path.open("rb") as f:
        assert dynamic_tags(ELFFile(f), "DT_SONAME") == [f"libemlog_ins.so.{api}"]
