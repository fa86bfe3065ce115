"""Batch execution of a design: serial, a local process pool, or a Dask cluster.

Each run (one design point at one noise level) is evaluated independently and its row is
appended to ``results.csv`` as soon as it finishes: one ``write`` of one complete line
on a file opened for appending, then ``fsync``, so a batch killed at any instant leaves
only whole rows (a torn last line, if the OS ever leaves one, is dropped on resume).
``--resume`` keeps the rows already written and runs only the missing run ids, so every
finished run is in the file exactly once.  A failing run (bad factor combination,
solver failure) is recorded with its status and reason and the batch goes on.

``manifest.json`` records the package, Exudyn and NumPy versions, seeds, SHA-256 hashes
of every input file and the design; a resume refuses to continue if the inputs changed.
"""

from __future__ import annotations

import csv
import hashlib
import io as _io
import json
import math
import os
import platform
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rh_exudyn import __version__
from rh_exudyn.errors import SimulationError, SpecError

STATUS_OK = "ok"
STATUS_FAILED = "failed"
EXECUTORS = ("serial", "process", "dask")


@dataclass(frozen=True)
class Task:
    """One run of a batch: a design row at one noise level."""

    run_id: int
    std_order: int
    coded: tuple[float, ...]  # control factors, coded
    noise_level: str  # e.g. the ballast name
    noise_coded: float


@dataclass(frozen=True)
class Context:
    """What every run needs (pickled once per worker)."""

    vehicle: object  # spec.Vehicle
    factors: tuple  # factors.Factor
    events: tuple  # spec.Scenario
    grading: object  # ride.Grading
    targets: object  # scoring.Targets
    handling: str = "analytic"  # analytic | simulated (study key ``handling``)


def columns(factor_names, noise_name: str, response_names) -> list[str]:
    """Header of results.csv."""
    return (["run_id", "std_order", noise_name]
            + [f"coded_{n}" for n in factor_names] + [f"coded_{noise_name}"]
            + [f"natural_{n}" for n in factor_names]
            + list(response_names) + ["status", "error", "wall_time"])


def run_task(ctx: Context, task: Task) -> dict:
    """Evaluate one task; never raises for a bad run (the row says why)."""
    from rh_exudyn.study.evaluate import evaluate_ballast
    from rh_exudyn.study.factors import apply

    start = time.perf_counter()
    row = {"run_id": task.run_id, "std_order": task.std_order, "noise_level": task.noise_level,
           "noise_coded": task.noise_coded, "coded": list(task.coded),
           "natural": [f.display(f.natural(c)) for f, c in zip(ctx.factors, task.coded)]}
    try:
        vehicle = apply(ctx.vehicle, ctx.factors, task.coded)
        ev = evaluate_ballast(vehicle, task.noise_level, list(ctx.events), ctx.grading, ctx.targets,
                              handling_mode=ctx.handling)
        row.update(responses=ev.responses(), status=STATUS_OK, error="")
    except (SpecError, SimulationError) as exc:
        row.update(responses={}, status=STATUS_FAILED, error=str(exc))
    except Exception as exc:  # a bug must not kill the batch; the row carries the trace's last line
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        row.update(responses={}, status=STATUS_FAILED, error=f"internal error: {last}")
    row["wall_time"] = time.perf_counter() - start
    return row


# ---- process-pool worker state: the context is sent once per worker, not per task ----
_WORKER_CONTEXT: Context | None = None


def _init_worker(ctx: Context) -> None:
    global _WORKER_CONTEXT
    _WORKER_CONTEXT = ctx


def _run_in_worker(task: Task) -> dict:
    return run_task(_WORKER_CONTEXT, task)


class ResultsFile:
    """Append-only results.csv with whole-line writes and crash-safe resume."""

    def __init__(self, path: Path, header: list[str], noise_name: str, factor_names, response_names):
        self.path = Path(path)
        self.header = header
        self.noise_name = noise_name
        self.factor_names = list(factor_names)
        self.response_names = list(response_names)

    def existing(self) -> dict[int, dict]:
        """Rows already in the file, by run id; drops a torn last line and rewrites the file."""
        if not self.path.exists():
            return {}
        text = self.path.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        if not lines:
            return {}
        reader = csv.reader([lines[0]])
        found = next(reader)
        if found != self.header:
            raise SpecError("results.csv was written for another study (its columns differ); "
                            "use another --out folder or remove the file", str(self.path))
        rows, good = {}, [lines[0]]
        for line in lines[1:]:
            if not line.endswith("\n"):
                break  # torn last line from a kill: drop it
            values = next(csv.reader([line]))
            if len(values) != len(self.header):
                break
            rec = dict(zip(self.header, values))
            rid = int(rec["run_id"])
            if rid in rows:
                continue
            rows[rid] = rec
            good.append(line)
        if len(good) != len(lines):
            tmp = self.path.with_name(self.path.name + ".tmp")
            tmp.write_text("".join(good), encoding="utf-8")
            os.replace(tmp, self.path)
        return rows

    def start(self) -> None:
        if not self.path.exists():
            self._write(",".join(self.header) + "\n", mode="w")

    def append(self, row: dict) -> None:
        values = [row["run_id"], row["std_order"], row["noise_level"]]
        values += [_fmt(c) for c in row["coded"]] + [_fmt(row["noise_coded"])]
        values += [_fmt(v) for v in row["natural"]]
        values += [_fmt(row["responses"].get(n, float("nan"))) for n in self.response_names]
        values += [row["status"], row["error"].replace("\n", " "), _fmt(row["wall_time"])]
        buf = _io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(values)
        self._write(buf.getvalue())

    def _write(self, text: str, mode: str = "a") -> None:
        flags = os.O_WRONLY | os.O_CREAT | (os.O_APPEND if mode == "a" else os.O_TRUNC)
        fd = os.open(self.path, flags, 0o644)
        try:
            data = text.encode("utf-8")
            written = os.write(fd, data)
            if written != len(data):  # pragma: no cover - regular files write whole buffers
                os.write(fd, data[written:])
            os.fsync(fd)
        finally:
            os.close(fd)


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    v = float(v)
    return "nan" if not math.isfinite(v) else repr(v)


def file_hash(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            h.update(chunk)
    return h.hexdigest()


def manifest(inputs: dict[str, str], design: dict, seeds: dict) -> dict:
    """Provenance record of a batch."""
    import scipy

    from rh_exudyn.sim.model import exudyn_version

    return {
        "package": "rh-exudyn", "version": __version__,
        "python": platform.python_version(), "platform": platform.platform(),
        "exudyn": exudyn_version(),
        "numpy": np.__version__, "scipy": scipy.__version__,
        "inputs": {name: {"path": os.path.abspath(p), "sha256": file_hash(p)} for name, p in inputs.items()},
        "seeds": seeds, "design": design,
        "command": " ".join(sys.argv),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def _progress(total: int, quiet: bool):
    if quiet or not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    return tqdm(total=total, unit="run", file=sys.stderr, dynamic_ncols=True)


def run_batch(ctx: Context, tasks: list[Task], out: Path, *, header_info: dict, executor: str = "process",
              workers: int | None = None, scheduler: str | None = None, resume: bool = False,
              quiet: bool = False, inputs: dict[str, str] | None = None, design_record: dict | None = None,
              seeds: dict | None = None) -> dict:
    """Run ``tasks`` and write ``out/results.csv`` and ``out/manifest.json``.

    ``header_info`` = ``{"factor_names": [...], "noise_name": str, "response_names": [...]}``.
    Returns a summary: runs, done now, skipped (resumed), failures, wall time.
    """
    if executor not in EXECUTORS:
        raise SpecError(f"expected an executor in {list(EXECUTORS)}, got {executor!r}", key="--executor")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    header = columns(header_info["factor_names"], header_info["noise_name"], header_info["response_names"])
    results = ResultsFile(out / "results.csv", header, header_info["noise_name"], header_info["factor_names"],
                          header_info["response_names"])
    man_path = out / "manifest.json"
    record = manifest(inputs or {}, design_record or {}, seeds or {})
    if results.path.exists() and not resume:
        raise SpecError("results.csv exists; pass --resume to continue this batch or choose another --out",
                        str(results.path))
    if resume and man_path.exists():
        old = json.loads(man_path.read_text())
        changed = [k for k, v in record["inputs"].items()
                   if old.get("inputs", {}).get(k, {}).get("sha256") != v["sha256"]]
        if changed:
            raise SpecError(f"cannot resume: input file(s) {changed} changed since the batch started",
                            str(man_path))
    done = results.existing() if resume else {}
    results.start()
    tmp = man_path.with_name(man_path.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=2, default=str) + "\n")
    os.replace(tmp, man_path)

    todo = [t for t in tasks if t.run_id not in done]
    failures = sum(1 for r in done.values() if r["status"] != STATUS_OK)
    bar = _progress(len(tasks), quiet)
    if bar is not None:
        bar.update(len(done))
    start = time.perf_counter()
    new_failures = 0

    def record_row(row):
        nonlocal new_failures
        results.append(row)
        if row["status"] != STATUS_OK:
            new_failures += 1
        if bar is not None:
            bar.update(1)
            bar.set_postfix(failures=failures + new_failures)

    workers = workers or os.cpu_count() or 1
    if executor == "serial" or (executor == "process" and workers == 1):
        for task in todo:
            record_row(run_task(ctx, task))
    elif executor == "process":
        with ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(ctx,)) as pool:
            futures = [pool.submit(_run_in_worker, t) for t in todo]
            for fut in as_completed(futures):
                record_row(fut.result())
    else:
        _run_dask(ctx, todo, record_row, workers, scheduler)
    if bar is not None:
        bar.close()
    return {"runs": len(tasks), "run_now": len(todo), "skipped": len(done), "failures": failures + new_failures,
            "wall_time": time.perf_counter() - start, "results": str(results.path), "manifest": str(man_path)}


def _run_dask(ctx, todo, record_row, workers, scheduler):
    try:
        from dask.distributed import Client, LocalCluster, as_completed as dask_completed
    except ImportError:
        raise SpecError("the dask executor needs dask.distributed: pip install 'rh-exudyn[dask]'",
                        key="--executor") from None
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        ctx_future = client.scatter(ctx, broadcast=True)
        futures = [client.submit(run_task, ctx_future, t, pure=False) for t in todo]
        for fut in dask_completed(futures):
            record_row(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
