"""The scaffold the two Exudyn models share (:mod:`rh_exudyn.sim.ride_model`,
:mod:`rh_exudyn.sim.handling_model`): what running any of our systems in Exudyn takes,
apart from the mechanics each model builds.

It owns:

* :class:`ExudynModel`, the base of both models' systems: a fresh ``SystemContainer``
  per run (safe in a process pool), a ground coordinate for scalar connectors, compiled
  symbolic user functions kept alive as long as the system, sensors stored in memory
  (never written to files), the dynamic solve (console banners captured, SIGINT / SIGTERM
  routed so that an interrupt stops the solver and propagates as
  :class:`KeyboardInterrupt`, a solver exception raised as :class:`SimulationError`), the
  system's linearised matrices and freeing the system;
* :func:`simulation_settings`: the generalized-alpha settings both models start from
  (fixed step, files off, sensors at every step);
* the checks of the sensed outputs (:func:`check_rows`, :func:`check_finite`);
* the symbolic helpers both models' force laws are written with (:func:`real`,
  :func:`points_expr`).
"""

from __future__ import annotations

import contextlib
import io
import itertools
import signal
import threading

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from rh_exudyn.errors import SimulationError

_esym = exu.symbolic
_ids = itertools.count()
#: sensors are read from memory: no files, every output step stored
_SENSOR_STORAGE = dict(storeInternal=True, writeToFile=False)


# --------------------------------------------------------------------------------------
# symbolic helpers
# --------------------------------------------------------------------------------------
def real(v: float):
    """A symbolic constant (``exudyn.symbolic.Real``; ``IfThenElse`` and ``max`` want these,
    not plain floats)."""
    return _esym.Real(float(v))


def points_expr(x, xs, ys):
    """Symbolic piecewise-linear ``y(x)`` through (xs, ys), linear extension beyond both
    ends, as a balanced ``IfThenElse`` tree over its segments: only the branch taken is
    evaluated, log2(segments) comparisons per call."""

    def tree(lo: int, hi: int):
        if hi - lo == 1:
            slope = (ys[hi] - ys[lo]) / (xs[hi] - xs[lo])
            return real(ys[lo]) + real(slope) * (x - real(xs[lo]))
        mid = (lo + hi) // 2
        return _esym.IfThenElse(x < real(xs[mid]), tree(lo, mid), tree(mid, hi))

    return tree(0, len(xs) - 1)


# --------------------------------------------------------------------------------------
# the system
# --------------------------------------------------------------------------------------
class ExudynModel:
    """One Exudyn system, built fresh for every run; a model adds its items to ``mbs``,
    its sensors through :meth:`node_sensor` / :meth:`body_sensor`, and calls
    ``mbs.Assemble()``.

    ``uid`` is unique in the process: it keeps the names of a system's symbolic
    parameters (``exudyn.symbolic.Real(name, value)``) apart from another system's.
    """

    def __init__(self):
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self.uid = next(_ids)
        self.sensors: dict[str, int] = {}
        self._keep = []  # symbolic functions must outlive the simulation

    def ground_coordinate(self) -> int:
        """A ground node and the marker of its coordinate (the fixed end of scalar
        connectors, ``CoordinateSpringDamper``); returns the marker."""
        node = self.mbs.AddNode(eii.NodePointGround(name="ground node"))
        return self.mbs.AddMarker(eii.MarkerNodeCoordinate(name="ground coordinate", nodeNumber=node, coordinate=0))

    def set_symbolic(self, item: int, law, function: str = "springForceUserFunction") -> None:
        """Record the Python function ``law`` as a compiled symbolic user function and set
        it as the ``function`` parameter of object ``item``."""
        fn = CreateSymbolicUserFunction(self.mbs, law, function, item)
        self._keep.append(fn)
        self.mbs.SetObjectParameter(item, function, fn)

    def node_sensor(self, name: str, node: int, output) -> None:
        """Sensor ``name``: ``output`` (an ``exudyn.OutputVariableType``) of ``node``."""
        self.sensors[name] = self.mbs.AddSensor(eii.SensorNode(nodeNumber=node, outputVariableType=output,
                                                               **_SENSOR_STORAGE))

    def body_sensor(self, name: str, body: int, local_position, output) -> None:
        """Sensor ``name``: ``output`` of the point ``local_position`` (body frame, m) of ``body``."""
        self.sensors[name] = self.mbs.AddSensor(eii.SensorBody(bodyNumber=body, localPosition=local_position,
                                                               outputVariableType=output, **_SENSOR_STORAGE))

    def sensor(self, name: str) -> np.ndarray:
        """The stored outputs of sensor ``name``, one row per output step, time in column 0."""
        return np.array(self.mbs.GetSensorStoredData(self.sensors[name]))

    def solve(self, settings, where: str, interrupted: list) -> tuple[bool, str]:
        """Run Exudyn's dynamic solver with its console banners captured (it prints them
        through Python's stdout) and SIGINT / SIGTERM appended to ``interrupted``
        (:func:`signals_stop`: the model's pre-step function is to return False on it).

        Returns
        -------
        ok, console : tuple
            The solver's return value and the text it printed.

        Raises
        ------
        SimulationError
            When the solver raises (the message names its last line and the console's
            reason, :func:`console_reason`); ``where`` names the run.
        KeyboardInterrupt
            Instead, when the run was interrupted.
        """
        console = io.StringIO()
        with signals_stop(interrupted):
            try:
                with contextlib.redirect_stdout(console):
                    ok = self.mbs.SolveDynamic(settings)
            except Exception as exc:  # exudyn raises its own error types (RuntimeError subclasses)
                if interrupted:
                    raise KeyboardInterrupt from None
                text = str(exc).strip()
                raise SimulationError(f"the solver stopped: {text.splitlines()[-1] if text else type(exc).__name__}"
                                      f"{console_reason(console.getvalue())}", where) from None
        if interrupted:
            raise KeyboardInterrupt
        return ok, console.getvalue()

    def linearized_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, stiffness and damping matrices of the assembled system linearised by Exudyn
        (``mbs.ComputeLinearizedSystem``, ODE2 coordinates, constrained ones included) about
        its initial state; no time step is taken."""
        M, K, D = self.mbs.ComputeLinearizedSystem(exu.SimulationSettings())
        return np.array(M), np.array(K), np.array(D)

    def close(self) -> None:
        """Free the Exudyn system.  The system holds Python callables that refer back to
        it (pre-step function, symbolic functions), a cycle Python's collector cannot
        see through: without this every run would leak its sensor data (~0.7 kB/step)."""
        self.mbs.SetPreStepUserFunction(0)
        self.SC.Reset()
        self._keep.clear()


def simulation_settings(time_step: float, steps: int, newton_relative_tolerance: float,
                        spectral_radius: float):
    """Generalized-alpha settings of a run of ``steps`` fixed steps of ``time_step`` (s):
    modified Newton to ``newton_relative_tolerance``, the given spectral radius, quiet, no
    solution file, sensors stored at every step."""
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = steps
    s.timeIntegration.endTime = time_step * steps
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.newton.relativeTolerance = newton_relative_tolerance
    s.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    s.solution.file.write = False
    s.solution.sensors.writePeriod = time_step
    return s


# --------------------------------------------------------------------------------------
# solver failures
# --------------------------------------------------------------------------------------
@contextlib.contextmanager
def signals_stop(flag: list):
    """While an Exudyn solver runs Python user functions, SIGINT and SIGTERM append to
    ``flag`` (the pre-step function then stops the solver) instead of raising inside
    Exudyn's callback, where Exudyn reports the exception as a solver failure ("check your
    Python code!") and a batch records an interrupted run as a failed one.

    Only signals whose handler is a Python function (the default Ctrl-C handler, a batch's
    own) are routed; on leaving, the handlers are restored and the first signal received is
    handed to its handler (which raises :class:`KeyboardInterrupt` for the default and the
    batch's handlers; if it returns, KeyboardInterrupt is raised anyway: the run was
    stopped).  Outside the main thread the handlers cannot be set: unchanged."""
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            handler = signal.getsignal(sig)
            if callable(handler):
                previous[sig] = handler
                signal.signal(sig, lambda signum, frame: flag.append((signum, frame)))
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if flag and previous:
            signum, frame = flag[0]
            previous[signum](signum, frame)
            raise KeyboardInterrupt(signal.Signals(signum).name)


def console_reason(text: str) -> str:
    """The first informative line Exudyn printed (not its banner), for an error message."""
    for line in text.splitlines():
        line = line.strip(" *\t")
        if line and not line.upper().startswith(("DYNAMIC SOLVER FAILED", "USE SHOWHINTS")):
            return f" ({line[:200]})"
    return ""


def check_rows(rows: int, expected: int, where: str) -> None:
    """:class:`SimulationError` unless the solver wrote the ``expected`` number of output rows."""
    if rows != expected:
        raise SimulationError(f"expected {expected} output rows, the solver produced {rows}", where)


def check_finite(t: np.ndarray, arrays, where: str) -> None:
    """:class:`SimulationError` naming the first time of ``t`` at which a row of ``arrays``
    (each (n,) or (n, k)) holds a non-finite value, if one does."""
    if not all(np.all(np.isfinite(a)) for a in arrays):
        bad = int(np.argmax(~np.all(np.isfinite(np.column_stack(arrays)), axis=1)))
        raise SimulationError(f"non-finite state at t = {t[bad]:.4g} s", where)


def exudyn_version() -> str:
    """Version of the Exudyn in use (e.g. ``1.13.6``)."""
    return getattr(exu, "__version__", None) or exu.GetVersionString()
