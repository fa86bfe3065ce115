"""``rh-exudyn vehicle``: the model exactly as simulated, resolved to SI for a ballast."""

from __future__ import annotations

from rh_exudyn.files.io import load_vehicle
from rh_exudyn.mechanics.resolve import resolve
from rh_exudyn.files.spec import CORNERS
from rh_exudyn.cli._common import dumps


def register(sub) -> None:
    p = sub.add_parser("vehicle", help="print the resolved 7-DOF model (SI) for a ballast",
                       description="Resolve VEHICLE at a ballast (units, installation ratios, ballast masses, "
                                   "static equilibrium) and print the model exactly as simulated.")
    p.add_argument("vehicle", metavar="VEHICLE", help="vehicle YAML file")
    p.add_argument("--ballast", default="kerb_2front", help="ballast condition (default: kerb_2front)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def resolved_dict(rv) -> dict:
    """The resolved model as plain data (SI; keys documented in docs/vehicle.md)."""
    from rh_exudyn.sim.ride_model import natural_frequencies

    corners = {}
    bump, rebound, tyre_load, travel = rv.bump_clearance, rv.rebound_clearance, rv.static_tyre_load, rv.static_travel
    for i, (name, c) in enumerate(zip(CORNERS, rv.corners)):
        corners[name] = {
            "position": list(c.position),
            "unsprung_mass": c.unsprung_mass,
            "wheel_rate": c.wheel_rate,
            "anti_roll_rate": c.anti_roll_rate,
            "spring_preload": c.preload,
            "damper_curve": [list(p) for p in zip(c.damper_curve.x, c.damper_curve.y)],
            "tyre_rate": c.tyre_rate,
            "tyre_damping": c.tyre_damping,
            "tyre_deflection_design": c.tyre_deflection_design,
            "contact_length": c.contact_length,
            "tyre_free_radius": c.tyre_free_radius,
            "bump_clearance": float(bump[i]),
            "bump_clearance_design": c.bump_clearance_design,
            "bumper_curve": [list(p) for p in zip(c.bumper_curve.x, c.bumper_curve.y)],
            "rebound_clearance": float(rebound[i]),
            "rebound_clearance_design": c.rebound_clearance_design,
            "rebound_curve": [list(p) for p in zip(c.rebound_curve.x, c.rebound_curve.y)],
            "static_tyre_load": float(tyre_load[i]),
            "static_travel": float(travel[i]),
        }
    J = rv.inertia_tensor
    return {
        "vehicle": rv.name,
        "ballast": rv.ballast,
        "sprung_mass": rv.sprung_mass,
        "total_mass": rv.total_mass,
        "roll_inertia": float(J[0, 0]),
        "pitch_inertia": float(J[1, 1]),
        "yaw_inertia": float(J[2, 2]),
        "inertia_tensor": J.tolist(),
        "cg_to_front_axle": rv.cg_to_front_axle,
        "cg_lateral": rv.cg[1],
        "wheelbase": rv.wheelbase,
        "cg_height": rv.cg_height,
        "gravity": rv.gravity,
        "seat": list(rv.seat),
        "seat_point_local": [rv.seat[0], rv.seat[1], 0.0],
        "conventions": {
            "frame": "ISO 8855: x forward, y left, z up; roll about +x (left side up), pitch about +y "
                     "(nose down); corners FL, FR, RL, RR; positions from the ballasted sprung CG",
            "body_kinematics": "exact rigid-body rotation R = Rx(roll) Ry(pitch), yaw locked: a corner at "
                               "(x, y) is at z + y sin(roll) - x cos(roll) sin(pitch)",
            "travel": "compression positive; the force laws use travel c from the kerb design position "
                      "(static_travel = c at this ballast); the ride outputs' travel_C is c - static_travel",
            "spring": "force pushing the body up = spring_preload + wheel_rate * c",
            "damper": "force pushing the body up = -damper_curve(extension velocity)",
            "bumper": "bumper_curve(c - bump_clearance_design) for c > bump_clearance_design, i.e. compression "
                      "beyond bump_clearance measured from this ballast's static position; else 0",
            "rebound_stop": "-rebound_curve(-c - rebound_clearance_design) beyond the clearance; else 0",
            "anti_roll": "(anti_roll_rate / 2) (c_left - c_right) on the left corner, opposite on the right",
            "tyre": "force pushing the wheel up = max(0, tyre_rate * comp + tyre_damping * d(comp)/dt) while "
                    "comp = tyre_deflection_design + road_z - wheel_z > 0, else 0 (lift-off); wheel_z from "
                    "the design position",
            "curves": "piecewise linear through their points, extended linearly with the end segments' slopes",
            "seat": "seat_az is the vertical acceleration of the body point seat_point_local (at the CG's height)",
            "gravity": "acts on every mass; the run starts in static equilibrium (static_state)",
        },
        "static_state": {"body_z": rv.q_static[0], "body_roll": rv.q_static[1], "body_pitch": rv.q_static[2],
                         "wheel_z": list(rv.q_static[3:])},
        "corners": corners,
        "natural_frequencies_hz": natural_frequencies(rv).tolist(),
    }


def run(args) -> int:
    vehicle = load_vehicle(args.vehicle)
    rv = resolve(vehicle, vehicle.ballast(args.ballast).name)
    data = resolved_dict(rv)
    if args.json:
        print(dumps(data))
        return 0
    print(f"{data['vehicle']} at ballast {data['ballast']}")
    print(f"  sprung mass {data['sprung_mass']:.1f} kg, total {data['total_mass']:.1f} kg, "
          f"CG {data['cg_to_front_axle']:.3f} m behind the front axle, {data['cg_height']:.3f} m high")
    print(f"  inertia roll/pitch/yaw {data['roll_inertia']:.0f} / {data['pitch_inertia']:.0f} / "
          f"{data['yaw_inertia']:.0f} kg m^2 (about the sprung CG); wheelbase {data['wheelbase']:.3f} m")
    print("  corner  wheel rate  anti-roll   tyre rate   static load  bump clr  rebound clr  static travel")
    for name, c in data["corners"].items():
        print(f"  {name:6s} {c['wheel_rate'] / 1e3:7.2f} N/mm {c['anti_roll_rate'] / 1e3:6.2f} N/mm "
              f"{c['tyre_rate'] / 1e3:7.1f} N/mm {c['static_tyre_load']:9.0f} N {c['bump_clearance'] * 1e3:7.1f} mm "
              f"{c['rebound_clearance'] * 1e3:8.1f} mm {c['static_travel'] * 1e3:9.1f} mm")
    print("  natural frequencies (Exudyn, linearised): "
          + ", ".join(f"{f:.2f}" for f in data["natural_frequencies_hz"]) + " Hz")
    return 0
