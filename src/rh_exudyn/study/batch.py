"""Batch execution of a design: serial, a local process pool, or a Dask cluster.

Each run (one design point at one noise level) is evaluated independently and its row is
appended to ``results.csv`` as soon as it finishes (the format and its guarantees belong
to :mod:`rh_exudyn.study.results`).  A failing run (bad factor combination, solver
failure) is recorded with its status and reason and the batch goes on; a batch in which
every run failed raises :class:`~rh_exudyn.errors.SimulationError`.

The caller holds the folder's lock (:class:`~rh_exudyn.study.results.FolderLock`) for
the whole batch.  ``resume`` continues exactly the same study or refuses: the manifest
must exist, parse and record the same inputs (hashes), versions, columns and design, and
``results.csv`` must read strictly (only a torn last line is cut off).

Interrupts: SIGINT (KeyboardInterrupt), SIGTERM and a failed write stop the pool at
once (pending runs cancelled, workers terminated) and keep every finished row; pool
workers ignore SIGINT and die with their parent (``PR_SET_PDEATHSIG`` on Linux, a
parent watchdog elsewhere), so a SIGKILLed batch leaves no orphaned workers.  A worker
that dies (killed, out of memory) ends the batch with a SimulationError.
"""

from __future__ import annotations

import dataclasses
import os
import platform
import signal
import sys
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rh_exudyn import __version__
from rh_exudyn.errors import SimulationError, SpecError
from rh_exudyn.study import results as rf
from rh_exudyn.study.results import STATUS_FAILED, STATUS_OK

EXECUTORS = ("serial", "process", "dask")


@dataclass(frozen=True)
class Task:
    """One run of a batch: a design row at one noise level.

    ``noise_level`` is the level's name (``"gvm"``), ``coded_noise`` its coded value.
    """

    run_id: int
    std_order: int
    coded: tuple[float, ...]  # control factors, coded
    noise_level: str
    coded_noise: float


@dataclass(frozen=True)
class Context:
    """What every run needs (pickled once per worker)."""

    vehicle: object  # spec.Vehicle
    factors: tuple  # factors.Factor
    events: tuple  # spec.Scenario
    grading: object  # ride.Grading
    targets: object  # scoring.Targets
    handling: str = "analytic"  # analytic | simulated (study key ``handling``)


def run_task(ctx: Context, task: Task) -> dict:
    """Evaluate one task; never raises for a bad run (the row says why)."""
    from rh_exudyn.study.evaluate import evaluate_ballast
    from rh_exudyn.study.factors import apply

    start = time.perf_counter()
    row = {"run_id": task.run_id, "std_order": task.std_order, "noise_level": task.noise_level,
           "coded_noise": task.coded_noise, "coded": list(task.coded)}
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


def _die_with_parent(parent: int) -> None:
    """Make this worker exit when the batch process ``parent`` dies (even by SIGKILL).

    A worker forked by the batch process asks the kernel for SIGKILL when its parent dies
    (Linux ``PR_SET_PDEATHSIG``); otherwise (another platform, or a worker started by a
    fork server) a daemon thread polls the batch process and exits when it is gone.
    """
    if sys.platform.startswith("linux") and os.getppid() == parent:
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(1, signal.SIGKILL, 0, 0, 0) == 0:  # PR_SET_PDEATHSIG
                if os.getppid() != parent:  # the parent died before prctl took effect
                    os._exit(1)
                return
        except (OSError, AttributeError):  # pragma: no cover - no usable libc
            pass

    def alive() -> bool:
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            return False
        except PermissionError:  # pragma: no cover - a pid reused by another user's process
            return True
        return True

    def watch():  # pragma: no cover - exercised only without PR_SET_PDEATHSIG
        while alive():
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _init_worker(ctx: Context, parent: int) -> None:
    global _WORKER_CONTEXT
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the batch process handles Ctrl-C for the pool
    _die_with_parent(parent)
    _WORKER_CONTEXT = ctx


# ------------------------------------------------------------------------------ manifest


def _input_path(role: str, path: str) -> Path:
    """The file behind an input role; a bare name is a bundled file."""
    from rh_exudyn.files.bundled import locate

    kind = "scenario" if role.startswith("event:") else role
    try:
        return locate(path, kind)
    except SpecError:
        return Path(path)


def input_hashes(inputs: dict[str, str]) -> dict[str, dict]:
    """Role -> ``{"path", "sha256"}`` of every input file (bundled names resolved)."""
    out = {}
    for role, p in inputs.items():
        path = _input_path(role, p)
        try:
            out[role] = {"path": os.path.abspath(path), "sha256": rf.file_hash(path)}
        except OSError as exc:
            raise SpecError(f"cannot read the input file ({exc.strerror})", file=str(path), key=role) from None
    return out


def manifest(inputs: dict[str, str], design: dict, seeds: dict, layout: rf.Layout | None = None) -> dict:
    """Provenance record of a batch (what a resume checks: see results.check_same_study)."""
    import scipy

    from rh_exudyn.sim.ride_model import exudyn_version

    out = {
        "package": "rh-exudyn", "version": __version__, "results_format": rf.RESULTS_FORMAT,
        "python": platform.python_version(), "platform": platform.platform(),
        "exudyn": exudyn_version(),
        "numpy": np.__version__, "scipy": scipy.__version__,
        "inputs": input_hashes(inputs),
        "seeds": seeds, "design": design,
        "command": " ".join(sys.argv),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    if layout is not None:
        out["columns"] = layout.columns
        out["factors"] = [dataclasses.asdict(f) for f in layout.factors]
        out["noise"] = layout.noise_name
    return out


#: seconds between two plain progress lines when stderr is not a terminal (a log, CI)
PROGRESS_INTERVAL = 10.0

#: short stage names of the analyses' batches, by the start of their ``purpose``
_STAGE_NAMES = (("confirmation of trade-off front", "trade-off front"), ("simulated tolerance", "robustness"))


def stage_label(design_record: dict | None) -> str:
    """The progress label of a batch: its ``purpose`` (shortened), else base design or augmentation."""
    record = design_record or {}
    purpose = str(record.get("purpose") or "").strip()
    if not purpose:
        return "augmentation" if record.get("augmented_runs") else "base design"
    for start, name in _STAGE_NAMES:
        if purpose.startswith(start):
            return name
    return purpose if len(purpose) <= 40 else purpose[:39] + "\u2026"


def _clock_text(seconds: float) -> str:
    seconds = max(0.0, seconds)
    if seconds < 100:
        return f"{seconds:.0f} s"
    m, s = divmod(int(round(seconds)), 60)
    return f"{m} min {s:02d} s" if m < 60 else f"{m // 60} h {m % 60:02d} min"


class Progress:
    """Progress of a batch on ``stream`` (stderr): a tqdm bar on a terminal, else a plain line
    (``[base design] 64/132 runs, 2 failed, 41 s, ETA 44 s``) at most every ``interval``
    seconds and one when the batch ends; nothing when ``quiet``.

    ``done`` runs were finished before (a resume): they count in the total, not in the ETA.
    """

    def __init__(self, total: int, label: str, *, done: int = 0, quiet: bool = False, stream=None,
                 interval: float = PROGRESS_INTERVAL, clock=time.monotonic, tty: bool | None = None):
        self.total, self.label, self.done, self.failed = int(total), label, int(done), 0
        self.stream = sys.stderr if stream is None else stream
        self.quiet, self.interval, self.clock = quiet, float(interval), clock
        self.start = self.last = clock()
        self.first_done = self.done
        self._last_done: int | None = None
        self.bar = None
        if quiet:
            return
        if tty is None:
            isatty = getattr(self.stream, "isatty", None)
            tty = bool(isatty and isatty())
        self.tty = tty
        if tty:
            try:
                from tqdm import tqdm
            except ImportError:  # pragma: no cover
                self.tty = False
            else:
                self.bar = tqdm(total=self.total, initial=self.done, unit="run", file=self.stream,
                                dynamic_ncols=True, desc=label)

    def update(self, n: int = 1, failures: int | None = None) -> None:
        self.done += n
        if failures is not None:
            self.failed = failures
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.update(n)
            self.bar.set_postfix(failed=self.failed)
            return
        now = self.clock()
        if now - self.last >= self.interval:
            self.last = now
            self._line(now)

    def line(self, now: float | None = None) -> str:
        """The plain progress line at clock time ``now``."""
        now = self.clock() if now is None else now
        elapsed = now - self.start
        text = f"[{self.label}] {self.done}/{self.total} runs, {self.failed} failed, {_clock_text(elapsed)}"
        ran, left = self.done - self.first_done, self.total - self.done
        if left > 0 and ran > 0:
            text += f", ETA {_clock_text(elapsed / ran * left)}"
        return text

    def _line(self, now: float, final: bool = False) -> None:
        text = self.line(now)
        if final and self._last_done == self.done:  # the last line already said this
            return
        self._last_done = self.done
        try:
            print(text, file=self.stream, flush=True)
        except (OSError, ValueError):  # a closed or broken log must not stop the batch
            pass

    def close(self) -> None:
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        else:
            self._line(self.clock(), final=True)
            self.quiet = True  # closed: no further line


class _WriteError(Exception):
    """A row could not be appended to results.csv (disk full, I/O error)."""


class _Signals:
    """SIGINT and SIGTERM raise KeyboardInterrupt, but never in the middle of writing a row.

    A signal that arrives while a row is written is held until the write is done, so a
    row is counted exactly when it is in the file.
    """

    def __init__(self):
        self.writing = False
        self.pending: int | None = None
        self.previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc):
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)

    def _handle(self, signum, frame):
        if self.writing:
            self.pending = signum
        else:
            raise KeyboardInterrupt(signal.Signals(signum).name)

    def write(self, func, *args) -> None:
        """``func(*args)`` with signals held; call :meth:`deliver` once the row is counted."""
        self.writing = True
        try:
            func(*args)
        finally:
            self.writing = False

    def deliver(self) -> None:
        if self.pending is not None:
            signum, self.pending = self.pending, None
            raise KeyboardInterrupt(signal.Signals(signum).name)


def capped_workers(workers: int | None, n_tasks: int) -> int:
    """Workers actually used: at most the tasks left and the cores (at least 1)."""
    cores = os.cpu_count() or 1
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SpecError(f"expected an integer >= 1, found {workers!r}", key="workers")
    return max(1, min(workers or cores, cores, n_tasks or 1))


def run_batch(ctx: Context, tasks: list[Task], out, *, layout: rf.Layout, executor: str = "process",
              workers: int | None = None, scheduler: str | None = None, resume: bool = False,
              quiet: bool = False, inputs: dict[str, str] | None = None, design_record: dict | None = None,
              seeds: dict | None = None, label: str | None = None, all_failed_ok: bool = False) -> dict:
    """Run ``tasks`` and write ``out/results.csv`` and ``out/manifest.json``.

    The caller holds ``out``'s :class:`~rh_exudyn.study.results.FolderLock`.  Progress goes
    to stderr (:class:`Progress`) under ``label``, by default :func:`stage_label` of
    ``design_record``; ``quiet`` silences it.  With ``all_failed_ok`` a batch whose every
    run failed returns (its rows say why) instead of raising: a caller that takes a failed
    run as a result (a search stepping past a point that cannot run).
    Returns a summary: runs, run now, skipped (resumed), failures, workers, wall time.

    Raises
    ------
    SpecError
        Bad executor or workers; an existing results.csv without ``resume``; a resume
        the folder cannot support (see module docstring); a bad ``--scheduler``.
    SimulationError
        Every run of the batch failed, or a pool worker died.
    KeyboardInterrupt
        SIGINT or SIGTERM; the finished rows are kept.
    """
    if executor not in EXECUTORS:
        raise SpecError(f"expected an executor in {list(EXECUTORS)}, got {executor!r}", key="executor")
    out = Path(out)
    results = out / rf.RESULTS_FILE
    man_path = out / rf.MANIFEST_FILE
    record = manifest(inputs or {}, design_record or {}, seeds or {}, layout)
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):  # pragma: no cover - the pipeline numbers runs uniquely
        raise SpecError("two runs of the batch have the same run id", key="run_id")
    if results.exists() and not resume:
        raise SpecError("results.csv exists; resume this batch or choose another output folder",
                        str(results))
    fin = None
    if resume:  # every check reads only: a refused resume leaves the folder as it was
        old = rf.read_manifest(man_path, "resuming")
        rf.check_same_study(old, record, str(man_path))
        record["created"] = old.get("created", record["created"])
        record["resumed"] = list(old.get("resumed", [])) + [time.strftime("%Y-%m-%dT%H:%M:%S%z")]
        if results.exists():
            expected = {t.run_id: rf.expected_cells(layout, t) for t in tasks}
            fin = rf.read_finished(results, layout.columns, ids, expected, layout.response_names)
    done = fin.rows if fin is not None else {}
    n_workers = capped_workers(workers, len(tasks) - len(done))
    client = cluster = None
    if executor == "dask":  # connect before any file is written: a bad --scheduler leaves nothing behind
        client, cluster = _dask_client(scheduler, n_workers)
    try:
        return _batch(ctx, tasks, results, man_path, layout, record, fin, executor, n_workers, quiet, client,
                      label or stage_label(design_record), all_failed_ok)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def _batch(ctx, tasks, results, man_path, layout, record, fin, executor, n_workers, quiet, client, label,
           all_failed_ok=False) -> dict:
    done = fin.rows if fin is not None else {}
    if fin is not None and fin.torn:
        os.truncate(results, fin.good_bytes)
    rf.write_json(man_path, record)  # first: a kill before the header still leaves a resumable folder
    if not results.exists():
        rf.append_line(results, ",".join(layout.columns) + "\n", create=True)

    todo = [t for t in tasks if t.run_id not in done]
    failures = sum(1 for r in done.values() if r[rf.STATUS] != STATUS_OK)
    first_error = next((r[rf.ERROR] for r in done.values() if r[rf.STATUS] != STATUS_OK), "")
    bar = Progress(len(tasks), label, done=len(done), quiet=quiet)
    bar.failed = failures
    start = time.perf_counter()
    new = {"rows": 0, "failures": 0}

    signals = _Signals()

    def record_row(row):
        nonlocal first_error
        try:
            signals.write(rf.append_line, results, layout.line(row))
        except OSError as exc:
            raise _WriteError(exc.strerror or str(exc)) from None
        new["rows"] += 1
        if row["status"] != STATUS_OK:
            new["failures"] += 1
            first_error = first_error or row["error"]
        bar.update(1, failures + new["failures"])
        signals.deliver()

    try:
        signals.__enter__()
        if executor == "serial" or (executor == "process" and n_workers == 1):
            for task in todo:
                record_row(run_task(ctx, task))
        elif executor == "process":
            _run_pool(ctx, todo, record_row, n_workers)
        else:
            _run_dask(ctx, todo, record_row, client)
    except KeyboardInterrupt:
        print(f"batch stopped: {len(done) + new['rows']} of {len(tasks)} runs are in {results}; resume the batch "
              "to continue", file=sys.stderr)
        raise
    except _WriteError as exc:  # the pool is already stopped
        raise SpecError(f"cannot write ({exc}); the pool was stopped and {len(done) + new['rows']} "
                        f"of {len(tasks)} runs are in the file: resume the batch to continue", str(results)) from None
    finally:
        signals.__exit__()
        bar.close()
    n_failed = failures + new["failures"]
    if tasks and n_failed == len(tasks) and not all_failed_ok:
        raise SimulationError(f"every run of the batch failed ({n_failed} of {len(tasks)}; rows in {results}); "
                              f"the first: {first_error[:300]}")
    return {"runs": len(tasks), "run_now": len(todo), "skipped": len(done), "failures": n_failed,
            "workers": 1 if executor == "serial" else n_workers, "wall_time": time.perf_counter() - start,
            "results": str(results),
            "manifest": str(man_path)}


_WORKER_FUNCTION = None


def _init_generic_worker(ctx, function, parent: int) -> None:
    global _WORKER_FUNCTION
    _init_worker(ctx, parent)
    _WORKER_FUNCTION = function


def _call_in_worker(item):
    return _WORKER_FUNCTION(_WORKER_CONTEXT, item)


def map_in_pool(ctx, function, items, on_result, workers: int, *,
                died: str = "a pool worker process died (killed, or out of memory)") -> None:
    """``on_result(function(ctx, item))`` for every item, in a pool of ``workers`` processes
    with the batch's guards: the context is sent once per worker; a worker dies with this
    process (even after SIGKILL) and ignores Ctrl-C, which this process handles: call it
    inside :func:`stop_on_signals`, and SIGINT or SIGTERM cancel the pending items and
    terminate the workers at once; a worker that dies is a :class:`SimulationError`.
    ``function`` must be a module-level function (it is pickled by name)."""
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_generic_worker,
                               initargs=(ctx, function, os.getpid()))
    try:
        futures = [pool.submit(_call_in_worker, item) for item in items]
        for fut in as_completed(futures):
            on_result(fut.result())
    except BrokenProcessPool:
        _stop_pool(pool)
        raise SimulationError(died) from None
    except BaseException:
        _stop_pool(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def stop_on_signals():
    """A context in which SIGINT and SIGTERM raise KeyboardInterrupt (in the main thread)."""
    return _Signals()


def _run_pool(ctx, todo, record_row, workers):
    map_in_pool(ctx, run_task, todo, record_row, workers,
                died="a pool worker process died (killed, or out of memory); every finished run is in results.csv: "
                     "resume the batch to continue")


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel the pending runs and terminate the workers now (their current runs are lost)."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=5)
        if p.is_alive():  # pragma: no cover - a worker ignoring SIGTERM
            p.kill()
            p.join(timeout=5)


def check_executor(executor: str, scheduler: str | None = None) -> None:
    """Refuse a bad executor, a missing dask or an unreachable ``--scheduler`` (SpecError).

    Called before the results folder and its lock are created, so that such a failure
    leaves nothing behind; with a scheduler it connects once and closes the client.
    """
    if executor not in EXECUTORS:
        raise SpecError(f"expected an executor in {list(EXECUTORS)}, got {executor!r}", key="executor")
    if executor != "dask":
        return
    if not scheduler:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise SpecError("the dask executor needs dask.distributed: pip install 'rh-exudyn[dask]'",
                            key="executor") from None
        return
    client, _ = _dask_client(scheduler, 1)
    client.close()


def _dask_client(scheduler, workers):
    """A dask.distributed client (and the LocalCluster it runs on, if started here)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise SpecError("the dask executor needs dask.distributed: pip install 'rh-exudyn[dask]'",
                        key="executor") from None
    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, ValueError, TypeError, TimeoutError) as exc:
            reason = " ".join(str(exc).split())[:200] or type(exc).__name__
            raise SpecError(f"cannot connect to the dask scheduler {scheduler[:100]!r}: {reason}",
                            key="scheduler") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def _run_dask(ctx, todo, record_row, client):
    from dask.distributed import as_completed as dask_completed

    futures = []
    try:
        ctx_future = client.scatter(ctx, broadcast=True)
        futures = [client.submit(run_task, ctx_future, t, pure=False) for t in todo]
        for fut in dask_completed(futures):
            try:
                row = fut.result()
            except Exception as exc:  # KilledWorker and the like: the task never finished
                raise SimulationError(f"a dask worker failed ({type(exc).__name__}); every finished run is in "
                                      "results.csv: resume the batch to continue") from None
            record_row(row)
    finally:
        if futures:
            client.cancel(futures)
