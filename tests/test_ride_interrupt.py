"""Ctrl-C / SIGTERM during a ride run: an interrupt, never a solver failure (the batch
would record it as a failed run and go on)."""

from __future__ import annotations

import dataclasses
import os
import signal
import threading

import pytest

from rh_exudyn.errors import SimulationError
from rh_exudyn.files.io import load_scenario, load_vehicle
from rh_exudyn.sim import ride_model
from rh_exudyn.sim import simulation



pytestmark = pytest.mark.usefixtures("ctrl_c_raises")

def _interrupt_once_running(monkeypatch, sig=signal.SIGINT):
    real = ride_model._settings

    def settings_then_signal(*args, **kwargs):  # called just before the solver starts
        threading.Timer(0.2, os.kill, (os.getpid(), sig)).start()
        return real(*args, **kwargs)

    monkeypatch.setattr(ride_model, "_settings", settings_then_signal)


def _long_run():
    """The bundled car on the cats' eyes run for 40 s (80000 steps, a few seconds of solve), so that a
    signal sent 0.2 s after the solver starts always lands inside it."""
    return load_vehicle("compact_hatchback"), dataclasses.replace(load_scenario("cats_eyes"), duration=40.0)


def test_sigint_during_a_ride_run_is_an_interrupt(monkeypatch):
    vehicle, scenario = _long_run()
    _interrupt_once_running(monkeypatch)
    with pytest.raises(KeyboardInterrupt):
        simulation.run(vehicle, scenario, "kerb_2front")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored


def test_a_batch_handler_gets_the_signal_after_the_solver(monkeypatch):
    """The batch's own handler (SIGINT and SIGTERM raise KeyboardInterrupt): before, it raised
    inside Exudyn's callback and the run came back as SimulationError ("check your Python code")."""
    vehicle, scenario = _long_run()
    seen = []

    def batch_handler(signum, frame):
        seen.append(signum)
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = signal.signal(signal.SIGTERM, batch_handler)
    try:
        _interrupt_once_running(monkeypatch, signal.SIGTERM)
        try:
            simulation.run(vehicle, scenario, "kerb_2front")
        except SimulationError as exc:  # the bug: an interrupt reported as a solver failure
            pytest.fail(f"interrupt reported as a solver failure: {exc}")
        except KeyboardInterrupt as exc:
            assert str(exc) == "SIGTERM"
        else:
            pytest.fail("the run was not interrupted")
        assert seen == [signal.SIGTERM]
        assert signal.getsignal(signal.SIGTERM) is batch_handler  # restored
    finally:
        signal.signal(signal.SIGTERM, previous)
