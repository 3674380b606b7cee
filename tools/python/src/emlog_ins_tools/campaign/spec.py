"""A campaign's specification: its options, its grid cells, its chunks (``campaign.json``).

Values on the command line are SI numbers, or a number with one of the display units of
:data:`UNITS` (``1deg/s``, ``20arcmin``, ``0.5deg``), converted to SI here, once.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

#: Display units accepted after a number, and their SI factor.
UNITS = {
    "": 1.0,
    "rad": 1.0,
    "deg": math.pi / 180.0,
    "arcmin": math.pi / 180.0 / 60.0,
    "arcsec": math.pi / 180.0 / 3600.0,
    "rad/s": 1.0,
    "deg/s": math.pi / 180.0,
    "deg/h": math.pi / 180.0 / 3600.0,
    "s": 1.0,
    "min": 60.0,
    "m": 1.0,
    "m/s": 1.0,
}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/]*)\s*$")


def parse_value(text: str) -> float:
    """A number with an optional unit of :data:`UNITS`, in SI."""
    m = _NUMBER.match(text)
    if not m or m.group(2) not in UNITS:
        raise ValueError(f"{text!r}: expected a number with an optional unit ({', '.join(u for u in UNITS if u)})")
    return float(m.group(1)) * UNITS[m.group(2)]


def parse_set(text: str) -> tuple[str, float]:
    """``NAME=VALUE``."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise ValueError(f"{text!r}: expected NAME=VALUE")
    return name.strip(), parse_value(value)


def parse_grid(text: str) -> tuple[str, list[float]]:
    """``NAME=V1,V2,...``."""
    name, sep, values = text.partition("=")
    if not sep or not name or not values:
        raise ValueError(f"{text!r}: expected NAME=V1,V2,...")
    return name.strip(), [parse_value(v) for v in values.split(",")]


def fmt_set(name: str, value: float) -> str:
    """``--set`` of the command line for one value, exactly (``repr`` round-trips)."""
    return f"{name}={value!r}"


@dataclass
class Campaign:
    """Everything that determines a campaign's numbers (and nothing that does not: the
    scheduler, the number of workers)."""

    runs: int
    seed: int
    duration: float
    record_every: float
    chunk_size: int
    sets: list[tuple[str, float]] = field(default_factory=list)
    grid: list[tuple[str, list[float]]] = field(default_factory=list)
    sideslip: float = 0.0
    fixes: list[str] = field(default_factory=list)
    fix_sigma: float | None = None

    def cells(self) -> list[dict[str, float]]:
        """The grid's cells, the first grid parameter varying slowest (one cell, ``{}``,
        without a grid)."""
        names = [n for n, _ in self.grid]
        return [dict(zip(names, combo)) for combo in itertools.product(*(v for _, v in self.grid))]

    def chunks(self) -> list[tuple[int, int]]:
        """(first, count) of every chunk of a cell."""
        return [(f, min(self.chunk_size, self.runs - f)) for f in range(0, self.runs, self.chunk_size)]

    def cli_options(self, cell: dict[str, float]) -> list[str]:
        """The options of ``emlog-ins-tools chunk`` for a cell, but --first and --count."""
        args = [
            "--seed", str(self.seed),
            "--duration", repr(self.duration),
            "--record-every", repr(self.record_every),
            "--sideslip", repr(self.sideslip),
        ]  # fmt: skip
        for f in self.fixes:
            args += ["--fix", f]
        if self.fix_sigma is not None:
            args += ["--fix-sigma", repr(self.fix_sigma)]
        for name, value in [*self.sets, *cell.items()]:
            args += ["--set", fmt_set(name, value)]
        return args

    def as_json(self) -> dict:
        d = asdict(self)
        d["sets"] = [[n, v] for n, v in self.sets]
        d["grid"] = [[n, list(v)] for n, v in self.grid]
        return d

    @classmethod
    def from_json(cls, d: dict) -> Campaign:
        d = dict(d)
        d["sets"] = [(n, float(v)) for n, v in d.get("sets", [])]
        d["grid"] = [(n, [float(x) for x in v]) for n, v in d.get("grid", [])]
        return cls(**d)


def cell_dir(out: Path, index: int) -> Path:
    """The records directory of a cell."""
    return out / "records" / f"cell-{index:04d}"


def chunk_path(out: Path, cell: int, first: int) -> Path:
    """The Parquet file of a chunk."""
    return cell_dir(out, cell) / f"chunk-{first:09d}.parquet"


def write_spec(out: Path, campaign: Campaign, extra: dict) -> None:
    """campaign.json: the campaign and what produced it."""
    doc = {"campaign": campaign.as_json(), **extra}
    (out / "campaign.json").write_text(json.dumps(doc, indent=2) + "\n")


def read_spec(out: Path) -> dict | None:
    """campaign.json of an earlier start, if any."""
    path = out / "campaign.json"
    return json.loads(path.read_text()) if path.is_file() else None
