"""The native code of a campaign: the ``emlog-ins-tools`` command line (Rust, ``tools/cli``)
and its record stream.

A campaign's unit of work is ``emlog-ins-tools chunk``: runs ``first .. first + count`` of a
Monte Carlo campaign, run by the core filter on the core simulator (never a Python copy of
either); its stdout is the record stream documented in ``tools/cli/src/chunk.rs``:

* ``EMLGCHK1``, a ``u32`` length and a JSON header with the record ``columns``;
* per run, in run order: ``u64`` run, ``u32`` status (0 done, 1 failed), ``u32`` n, then n
  records of ``f64`` (done) or n bytes of UTF-8, the error (failed). All little-endian.

:func:`decode` reads it into numpy arrays, :func:`encode` writes it back (for
``emlog-ins-tools consistency``, which reads the same stream on stdin).

Where the binary is, in this order: ``$EMLOG_INS_TOOLS``; ``emlog-ins-tools`` in this
interpreter's scripts directory (where the worker wheel installs it); on ``PATH``; the source
tree's ``target/release/emlog-ins-tools`` (``$CARGO_TARGET_DIR`` respected).
"""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sysconfig
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MAGIC = b"EMLGCHK1"
DONE = 0
FAILED = 1
BINARY = "emlog-ins-tools"


def cli_path() -> str:
    """The path of the ``emlog-ins-tools`` binary (see the module documentation)."""
    env = os.environ.get("EMLOG_INS_TOOLS")
    if env:
        return env
    scripts = Path(sysconfig.get_path("scripts")) / BINARY
    if scripts.is_file() and os.access(scripts, os.X_OK):
        return str(scripts)
    found = shutil.which(BINARY)
    if found:
        return found
    root = Path(__file__).resolve().parents[4]
    target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    if not target.is_absolute():
        target = root / target
    built = target / "release" / BINARY
    if built.is_file():
        return str(built)
    raise FileNotFoundError(
        f"{BINARY} not found: set EMLOG_INS_TOOLS, install the campaign wheel (docs/campaigns.md) "
        "or build it (cargo build --release -p emlog-ins-tools)"
    )


def cli_version() -> str:
    """``emlog-ins-tools --version`` of :func:`cli_path`."""
    out = subprocess.run([cli_path(), "--version"], capture_output=True, text=True, check=True)
    return out.stdout.strip()


class NativeError(RuntimeError):
    """The command line refused its arguments or failed as a whole (not a run's failure)."""


def run_cli(args: list[str], stdin: bytes | None = None) -> bytes:
    """Runs ``emlog-ins-tools ARGS``, returns its stdout; a non-zero exit is a
    :class:`NativeError` with its stderr."""
    proc = subprocess.run([cli_path(), *args], input=stdin, capture_output=True)
    if proc.returncode != 0:
        raise NativeError(f"emlog-ins-tools {' '.join(args)}: {proc.stderr.decode(errors='replace').strip()}")
    return proc.stdout


@dataclass
class Chunk:
    """The decoded records of a chunk of runs."""

    columns: list[str]
    #: (n_records, 1 + len(columns)): ``run`` then the columns, runs in order.
    records: np.ndarray
    #: (run, error) of every failed run.
    failed: list[tuple[int, str]] = field(default_factory=list)
    #: The runs done (in order).
    done: list[int] = field(default_factory=list)


def decode(data: bytes) -> Chunk:
    """Reads a record stream (see the module documentation)."""
    if data[:8] != MAGIC:
        raise ValueError("not a record stream (no EMLGCHK1 magic)")
    (n,) = struct.unpack_from("<I", data, 8)
    header = json.loads(data[12 : 12 + n])
    columns = list(header["columns"])
    ncols = len(columns)
    pos = 12 + n
    blocks, failed, done = [], [], []
    while pos < len(data):
        if pos + 16 > len(data):
            raise ValueError("the record stream ends inside a frame")
        run, status, k = struct.unpack_from("<QII", data, pos)
        pos += 16
        if status == DONE:
            size = 8 * k * ncols
            if pos + size > len(data):
                raise ValueError("the record stream ends inside a frame")
            values = np.frombuffer(data, dtype="<f8", count=k * ncols, offset=pos).reshape(k, ncols)
            block = np.empty((k, ncols + 1))
            block[:, 0] = run
            block[:, 1:] = values
            blocks.append(block)
            done.append(run)
            pos += size
        elif status == FAILED:
            failed.append((run, data[pos : pos + k].decode(errors="replace")))
            pos += k
        else:
            raise ValueError(f"run {run}: unknown frame status {status}")
    records = np.concatenate(blocks) if blocks else np.empty((0, ncols + 1))
    return Chunk(columns=columns, records=records, failed=failed, done=done)


def encode_header(columns: list[str]) -> bytes:
    """The stream's header for ``columns``."""
    text = json.dumps({"format": 1, "columns": columns}).encode()
    return MAGIC + struct.pack("<I", len(text)) + text


def encode_run(run: int, records: np.ndarray) -> bytes:
    """One done run's frame: ``records`` (n, len(columns)) in column order."""
    values = np.ascontiguousarray(records, dtype="<f8")
    return struct.pack("<QII", run, DONE, values.shape[0]) + values.tobytes()


def encode_failure(run: int, error: str) -> bytes:
    """One failed run's frame."""
    text = error.encode()
    return struct.pack("<QII", run, FAILED, len(text)) + text
