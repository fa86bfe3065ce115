"""The ride model's Exudyn items carry readable names (solver messages and look-ups name
what they mean): every corner's wheel, suspension and tyre, the body and the bars."""

from __future__ import annotations

from conftest import VEHICLE
from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.sim import ride_model


def test_ride_model_items_are_named_and_found_by_name():
    rv = resolve(load_vehicle(VEHICLE), "kerb_2front")
    m = ride_model._Model(rv, with_sensors=False)
    try:
        mbs = m.mbs
        names = [mbs.GetObject(i)["name"] for i in range(mbs.systemData.NumberOfObjects())]
        assert len(names) == len(set(names))  # unique
        for c in ride_model.CORNERS:
            for item in (f"wheel {c}", f"suspension {c}", f"tyre {c}"):
                assert item in names
        assert {"body", "anti-roll front"} <= set(names)
        assert mbs.GetObject(mbs.GetObjectNumber("tyre RR"))["objectType"] == "ConnectorCoordinateSpringDamper"
        assert mbs.GetNode(mbs.GetNodeNumber("body node"))["nodeType"] == "RigidBodyRxyz"
    finally:
        m.close()


def test_handling_model_items_are_named_and_found_by_name():
    from rh_exudyn.sim import handling_model as hm

    vehicle = load_vehicle(VEHICLE)
    rv = resolve(vehicle, "kerb_2front")
    m = hm._Model(vehicle, rv, 100 / 3.6, hm.HandlingModelOptions())
    try:
        mbs = m.mbs
        names = [mbs.GetObject(i)["name"] for i in range(mbs.systemData.NumberOfObjects())]
        assert len(names) == len(set(names))
        for c in ride_model.CORNERS:
            for item in (f"suspension {c}", f"steering {c}", f"tyre {c}"):
                assert item in names
        assert {"vehicle", "speed control", "anti-roll front"} <= set(names)
        assert mbs.GetObject(mbs.GetObjectNumber("tyre FL"))["objectType"] == "ConnectorRigidBodySpringDamper"
    finally:
        close = getattr(m, "close", None)
        if close:
            close()
