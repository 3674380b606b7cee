"""Zips a staged FMU directory into a reproducible ``.fmu`` archive.

Usage: ``python3 -m emlog_ins_tools.fmu_package STAGING_DIR OUT.fmu``

Standard library only: ``tools/build-fmu`` runs it on the system ``python3`` from the source
tree (``PYTHONPATH=tools/python/src``), without the project's venv.

Both FMI versions are packaged the same way; the version is the staged
``modelDescription.xml``'s ``fmiVersion``. The archive follows the distribution rules
(FMI 2.0.5 §2.3, FMI 3.0.2 §2.5): deflate compression, forward slashes, no entry that starts
with ``.`` or ``/``, no links, no directory entries. It is reproducible: entries sorted by name, a fixed timestamp
(1980-01-01 00:00:00, the earliest a zip can store), fixed permissions (0644), Unix as the
creating system, no extra fields; so the same staged files always give the same bytes.

Before writing, the staged tree is checked: ``modelDescription.xml`` is FMI 2.0 with a GUID
(or FMI 3.0 with an ``instantiationToken``) and a ``CoSimulation`` element whose
``modelIdentifier`` names the binary ``binaries/linux64/<modelIdentifier>.so`` (FMI 3.0:
``binaries/x86_64-linux/<modelIdentifier>.so``). Prints ``<path> <guid or token>`` on success.
"""

from __future__ import annotations

import os
import stat
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from . import model_description

#: The timestamp of every entry (the zip format's epoch).
FIXED_DATE_TIME = (1980, 1, 1, 0, 0, 0)
#: Regular file, rw-r--r--.
FILE_MODE = stat.S_IFREG | 0o644
#: Zip "version made by" host: Unix.
CREATE_SYSTEM_UNIX = 3
#: The binary's folder for Linux x86-64, by FMI version.
PLATFORM_DIR = {"2.0": "linux64", "3.0": "x86_64-linux"}


class PackagingError(Exception):
    """The staged directory cannot become a valid FMU."""


def _read_fmi3(md_path: Path) -> tuple[str, str | None]:
    """(instantiationToken, modelIdentifier) of an FMI 3.0 model description."""
    root = ET.parse(md_path).getroot()
    token = root.get("instantiationToken")
    if not token:
        raise PackagingError(f"{md_path}: no instantiationToken attribute")
    cs = root.find("CoSimulation")
    return token, (cs.get("modelIdentifier") if cs is not None else None)


def fmi_version(md_path: Path) -> str:
    """The ``fmiVersion`` of a ``modelDescription.xml`` (``2.0`` or ``3.0``)."""
    try:
        root = ET.parse(md_path).getroot()
    except ET.ParseError as e:
        raise PackagingError(f"{md_path}: not well-formed XML: {e}") from e
    version = root.get("fmiVersion")
    if root.tag != "fmiModelDescription" or version not in PLATFORM_DIR:
        raise PackagingError(f"{md_path}: not an FMI 2.0 or 3.0 model description")
    return version


def check_staging(staging: Path) -> tuple[str, str]:
    """Checks the staged tree; returns (guid or instantiation token, modelIdentifier)."""
    md_path = staging / model_description.FILE_NAME
    if not md_path.is_file():
        raise PackagingError(f"{md_path} is missing")
    version = fmi_version(md_path)
    if version == "3.0":
        guid, ident = _read_fmi3(md_path)
    else:
        try:
            md = model_description.read(md_path)
        except model_description.ModelDescriptionError as e:
            raise PackagingError(str(e)) from e
        guid, ident = md.guid, md.model_identifier
    if not ident:
        raise PackagingError(f"{md_path}: no <CoSimulation modelIdentifier=...>")
    binary = staging / "binaries" / PLATFORM_DIR[version] / f"{ident}.so"
    if not binary.is_file():
        raise PackagingError(f"{binary} is missing (modelIdentifier {ident!r})")
    return guid, ident


def staged_files(staging: Path) -> list[tuple[str, Path]]:
    """Every file under ``staging`` as (archive name, path), sorted by archive name."""
    out = []
    for dirpath, dirnames, filenames in os.walk(staging, followlinks=False):
        d = Path(dirpath)
        for name in dirnames:
            if (d / name).is_symlink():
                raise PackagingError(f"{d / name} is a symbolic link (not allowed in an FMU)")
        for name in filenames:
            p = d / name
            if p.is_symlink() or not p.is_file():
                raise PackagingError(f"{p} is a link or not a regular file")
            arc = p.relative_to(staging).as_posix()
            if any(part.startswith(".") for part in arc.split("/")):
                raise PackagingError(f"{arc}: entries starting with '.' are not allowed")
            out.append((arc, p))
    out.sort(key=lambda e: e[0])
    return out


def write_fmu(staging: Path, out: Path) -> str:
    """Writes ``out`` from ``staging``; returns the GUID."""
    guid, _ = check_staging(staging)
    files = staged_files(staging)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as zf:
        for arc, path in files:
            info = zipfile.ZipInfo(arc, date_time=FIXED_DATE_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = CREATE_SYSTEM_UNIX
            info.external_attr = FILE_MODE << 16
            zf.writestr(info, path.read_bytes(), compress_type=zipfile.ZIP_DEFLATED, compresslevel=9)
    os.replace(tmp, out)
    return guid


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print("usage: python3 -m emlog_ins_tools.fmu_package STAGING_DIR OUT.fmu", file=sys.stderr)
        return 2
    try:
        guid = write_fmu(Path(argv[1]), Path(argv[2]))
    except PackagingError as e:
        print(f"fmu_package: {e}", file=sys.stderr)
        return 1
    print(f"{argv[2]} {guid}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
