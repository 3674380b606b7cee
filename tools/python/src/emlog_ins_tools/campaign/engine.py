"""Running a campaign's chunks: in this process (``serial``) or on a Dask cluster.

The unit of work is :func:`run_chunk`: ``emlog-ins-tools chunk`` for runs ``first .. first +
count`` of one grid cell, its record stream turned into a Parquet file's bytes (returned to
the client, which writes the file: the workers need no shared file system). A task is pure
in its arguments, so a task that is run twice — a worker that died mid-chunk, Dask running it
again elsewhere (``retries``, and the scheduler's rescheduling of the tasks of a lost
worker) — gives the same bytes; a file is written whole under a temporary name and renamed,
so a chunk file that exists is complete, and an interrupted campaign resumes from the chunks
already written.

Parquet per chunk: one row per run and recorded instant, the columns ``run`` (int64) then
``t_s``, ``err_*``, ``sigma_*``, ``nees_*`` (float64, the command line's columns, in SI); the
failed runs and their errors in the file's key-value metadata ``emlog_ins.failed`` (JSON).
"""

from __future__ import annotations

import io
import itertools
import json
import os
import time
import uuid
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from . import native
from .spec import Campaign, chunk_path

FAILED_KEY = b"emlog_ins.failed"
RUNS_KEY = b"emlog_ins.runs"


def run_chunk(cli_options: list[str], first: int, count: int) -> dict:
    """Runs a chunk natively; returns ``{"parquet": bytes, "done": n, "failed": [[run,
    error], ...], "seconds": wall}``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    start = time.perf_counter()
    data = native.run_cli(["chunk", *cli_options, "--first", str(first), "--count", str(count)])
    chunk = native.decode(data)
    expected = list(range(first, first + count))
    got = sorted(chunk.done + [r for r, _ in chunk.failed])
    if got != expected:
        raise native.NativeError(f"chunk {first}+{count}: runs {got[:3]}... instead of {first}..{first + count - 1}")
    arrays = [pa.array(chunk.records[:, 0].astype("int64"))] + [
        pa.array(chunk.records[:, 1 + i]) for i in range(len(chunk.columns))
    ]
    table = pa.Table.from_arrays(arrays, names=["run", *chunk.columns])
    meta = {
        FAILED_KEY: json.dumps([[r, e] for r, e in chunk.failed]).encode(),
        RUNS_KEY: json.dumps([first, count]).encode(),
    }
    table = table.replace_schema_metadata(meta)
    buf = io.BytesIO()
    pq.write_table(table, buf, compression="zstd")
    return {
        "parquet": buf.getvalue(),
        "done": len(chunk.done),
        "failed": [[r, e] for r, e in chunk.failed],
        "seconds": time.perf_counter() - start,
    }


def write_atomic(path: Path, data: bytes) -> None:
    """Writes ``data`` to ``path`` under a temporary name, then renames it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def chunk_complete(path: Path, first: int, count: int) -> bool:
    """Whether a chunk file exists, is a readable Parquet file, and holds that chunk."""
    import pyarrow.parquet as pq

    if not path.is_file():
        return False
    try:
        meta = pq.read_schema(path).metadata or {}
        return json.loads(meta.get(RUNS_KEY, b"null")) == [first, count]
    except Exception:  # noqa: BLE001 - a damaged file is re-run
        return False


@dataclass
class Task:
    """One chunk of one cell."""

    cell: int
    first: int
    count: int
    options: list[str]


def tasks(campaign: Campaign, out: Path) -> tuple[list[Task], int]:
    """The chunks still to run, and the number of runs already written (resume)."""
    todo, written = [], 0
    for c, cell in enumerate(campaign.cells()):
        options = campaign.cli_options(cell)
        for first, count in campaign.chunks():
            if chunk_complete(chunk_path(out, c, first), first, count):
                written += count
            else:
                todo.append(Task(c, first, count, options))
    return todo, written


@dataclass
class Outcome:
    """What a start of the campaign did."""

    runs_total: int
    runs_resumed: int
    runs_done: int
    runs_failed: int
    wall_s: float
    #: From the cluster being up (workers connected) to the last chunk written.
    compute_s: float
    workers: int


def _progress(total: int, initial: int, quiet: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", desc="runs", disable=quiet, smoothing=0.1, dynamic_ncols=True)


def run_serial(todo: list[Task], out: Path, on_done: Callable[[Task, dict], None]) -> None:
    """Runs the chunks one after the other in this process."""
    for t in todo:
        on_done(t, run_chunk(t.options, t.first, t.count))


def run_dask(
    todo: list[Task],
    client,
    on_done: Callable[[Task, dict], None],
    retries: int = 3,
) -> None:
    """Runs the chunks on a Dask cluster, at most twice as many in flight as the cluster has
    worker threads, writing each as it completes."""
    from distributed import as_completed

    threads = max(1, sum(client.nthreads().values()))
    window = 2 * threads
    pending = iter(todo)
    futures = {}

    def submit(t: Task):
        f = client.submit(
            run_chunk, t.options, t.first, t.count, retries=retries, pure=False, key=f"chunk-{t.cell}-{t.first}-{uuid.uuid4().hex[:8]}"
        )
        futures[f.key] = t
        return f

    ac = as_completed([submit(t) for t in itertools.islice(pending, window)])
    for future in ac:
        t = futures.pop(future.key)
        result = future.result()
        future.release()
        on_done(t, result)
        nxt = next(pending, None)
        if nxt is not None:
            ac.add(submit(nxt))


def execute(
    campaign: Campaign,
    out: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    serial: bool = False,
    quiet: bool = False,
    cluster_hook: Callable | None = None,
) -> Outcome:
    """Runs every chunk not yet written; returns what was done. ``scheduler``: a Dask
    scheduler address (``tcp://HOST:PORT``); without it a ``LocalCluster`` of ``workers``
    single-threaded worker processes (default: one per core); ``serial``: no Dask at all.
    ``cluster_hook(client)`` is called once the client is up (the tests kill a worker with
    it)."""
    todo, resumed = tasks(campaign, out)
    total = campaign.runs * len(campaign.cells())
    stats = {"done": 0, "failed": 0}
    bar = _progress(total, resumed, quiet)

    def on_done(t: Task, result: dict) -> None:
        write_atomic(chunk_path(out, t.cell, t.first), result["parquet"])
        stats["done"] += result["done"]
        stats["failed"] += len(result["failed"])
        bar.update(t.count)
        if result["failed"]:
            bar.set_postfix(failed=stats["failed"])

    start = time.perf_counter()
    ready = start
    n_workers = 1
    try:
        if serial or not todo:
            run_serial(todo, out, on_done)
        else:
            from distributed import Client, LocalCluster

            if scheduler:
                client = Client(scheduler)
                cluster = None
            else:
                n = workers or os.cpu_count() or 1
                cluster = LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40
                )
                client = Client(cluster)
                client.wait_for_workers(n)
            interrupted = False
            try:
                n_workers = len(client.nthreads())
                ready = time.perf_counter()
                if cluster_hook is not None:
                    cluster_hook(client)
                run_dask(todo, client, on_done)
            except KeyboardInterrupt:
                interrupted = True
                raise
            finally:
                # Interrupted: do not wait for the chunks in flight (their files are not
                # written; a resume runs them again) — the workers are stopped, and each
                # one's emlog-ins-tools ends at its next run, when its output pipe is gone.
                if interrupted:
                    client.close(timeout=5)
                    if cluster is not None:
                        cluster.close(timeout=5)
                else:
                    client.close()
                    if cluster is not None:
                        cluster.close()
    finally:
        bar.close()
    return Outcome(
        runs_total=total,
        runs_resumed=resumed,
        runs_done=stats["done"],
        runs_failed=stats["failed"],
        wall_s=time.perf_counter() - start,
        compute_s=time.perf_counter() - ready,
        workers=n_workers,
    )


def check_build_reproduces(campaign: Campaign, out: Path) -> int | None:
    """Before a resume: whether this build of the native code gives, bit for bit, the records
    that the chunks already written hold — one run (the first of the first complete chunk) is
    run again and compared with its rows. The version string alone cannot tell two builds of
    the same version apart, and a campaign of two builds would be two campaigns. Returns the
    run checked (``None``: nothing written yet); raises :class:`ValueError` on a difference."""
    import numpy as np
    import pyarrow.parquet as pq

    for c, cell in enumerate(campaign.cells()):
        for first, count in campaign.chunks():
            path = chunk_path(out, c, first)
            if not chunk_complete(path, first, count):
                continue
            written = pq.read_table(path)
            runs = written.column("run").to_numpy()
            if not (runs == first).any():  # the chunk's first run failed: no rows to compare
                continue
            again = pq.read_table(io.BytesIO(run_chunk(campaign.cli_options(cell), first, 1)["parquet"]))
            same = again.column_names == written.column_names and again.num_rows == int((runs == first).sum())
            for name in written.column_names if same else []:
                a = again.column(name).to_numpy()
                b = written.column(name).to_numpy()[runs == first]
                same = np.array_equal(a.view(np.uint64), b.view(np.uint64)) if a.dtype == np.float64 else np.array_equal(a, b)
                if not same:
                    break
            if not same:
                raise ValueError(
                    f"{out}: this build of emlog-ins-tools does not reproduce run {first} of cell {c} as written "
                    "(the campaign was started with another build): resume it with that build, or use another --out"
                )
            return first
    return None


def clean_temporaries(out: Path) -> None:
    """Removes the temporary files of writes that were interrupted."""
    for tmp in (out / "records").glob("cell-*/.*.tmp"):
        tmp.unlink(missing_ok=True)


def read_failed(paths: Iterable[Path]) -> list[tuple[int, str]]:
    """(run, error) of every failed run recorded in the chunk files."""
    import pyarrow.parquet as pq

    out = []
    for p in paths:
        meta = pq.read_schema(p).metadata or {}
        out += [(int(r), str(e)) for r, e in json.loads(meta.get(FAILED_KEY, b"[]"))]
    return out
