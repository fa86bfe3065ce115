#!/usr/bin/env python
"""Speed and accuracy benchmark of the Exudyn 7-DOF ride model (``make bench``).

For each bundled event the Exudyn model is run through ``rh_exudyn.sim.simulation.run``
(road generation, enveloping, model build, solve and the full TimeHistory with every
link force), one warm-up and then the median of ``--repeat`` runs, and compared in the
same process with independent hand-written implementations of the same equations
(``benchmarks/hand_models.py``): a numba fixed-step RK4 loop and scipy ``solve_ivp``
(RK45, rtol 1e-6).  Accuracy is the RMS error of the seat acceleration against a
converged reference (Exudyn itself at 1/``--ref-factor`` of the event's step), in % of
the reference's RMS.  See benchmarks/README.md for what each figure means.

The script exits 0 whatever the figures, unless ``--strict`` is given (then 1 if a
target fails).
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import os
import platform
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import hand_models as hm  # noqa: E402

from rh_exudyn.files import io
from rh_exudyn.sim import ride_model
from rh_exudyn.sim import simulation  # noqa: E402
from rh_exudyn.mechanics.resolve import resolve  # noqa: E402

EVENTS = ("belgian_blocks", "cats_eyes", "potholes", "cross_ditch", "iso8608_class_c")

# targets of the issue
TARGET_WALL_10S = 0.25  # s wall for a 10 s event at 1 ms steps, outputs included
TARGET_VS_NUMBA = 6.0  # Exudyn wall / numba loop wall, at most
TARGET_VS_IVP = 50.0  # solve_ivp wall / Exudyn wall on belgian_blocks, at least
TARGET_ACCURACY = 2.0  # % RMS seat-acceleration error against the converged reference


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------
def timed(fn, repeat: int, warmup: int = 1):
    """Median wall time of ``fn()`` over ``repeat`` runs after ``warmup`` runs, the
    result of the last run, and all times."""
    out = None
    for _ in range(warmup):
        out = fn()
    times = []
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out, times


def rms_err(a, ref) -> float:
    """RMS of ``a - ref`` in % of the RMS of ``ref``."""
    a, ref = np.asarray(a), np.asarray(ref)
    return float(100.0 * np.sqrt(np.mean((a - ref) ** 2)) / np.sqrt(np.mean(ref ** 2)))


def pf(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def machine_info() -> list[str]:
    import exudyn
    import scipy
    lines = [f"machine : {platform.machine()} {platform.processor() or ''}".rstrip(),
             f"cpu     : {_cpu_model()}, {os.cpu_count()} logical cores"
             f" (affinity {len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else '?'})",
             f"python  : {platform.python_version()} ({platform.python_implementation()}) on {platform.platform()}",
             f"exudyn  : {getattr(exudyn, '__version__', '?')}   numpy {np.__version__}   scipy {scipy.__version__}   "
             f"numba {hm.numba.__version__ if hm.HAVE_NUMBA else 'not installed'}"]
    if hasattr(os, "getloadavg"):
        lines.append("load avg: %.2f %.2f %.2f (1/5/15 min; other jobs on the machine skew wall times)"
                     % os.getloadavg())
    return lines


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown cpu"


# --------------------------------------------------------------------------------------
# Exudyn variants (built from ride_model.py's pieces; for the speed-up study only)
# --------------------------------------------------------------------------------------
def _seg_tree(x, xs, ys, lo, hi):
    """Piecewise-linear curve (linear extension) as a balanced IfThenElse tree over its
    segments: only the branch taken is evaluated."""
    sym = ride_model._esym
    if hi - lo == 1:
        k = lo
        s = (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
        return sym.Real(float(ys[k])) + sym.Real(float(s)) * (x - sym.Real(float(xs[k])))
    mid = (lo + hi) // 2
    return sym.IfThenElse(x < sym.Real(float(xs[mid])), _seg_tree(x, xs, ys, lo, mid),
                          _seg_tree(x, xs, ys, mid, hi))


def tree_suspension_law(corner):
    """Same law as ``ride_model._suspension_law``, recorded with IfThenElse branches: the
    bumper and rebound stop only evaluated past their clearances, the damper curve as a
    segment tree (log2 of the segments instead of every hinge)."""
    sym = ride_model._esym
    R = lambda v: sym.Real(float(v))  # noqa: E731
    pre, kw = R(corner.preload), R(corner.wheel_rate)
    bc, rc = R(corner.bump_clearance_design), R(corner.rebound_clearance_design)
    dc, bcv, rcv = corner.damper_curve, corner.bumper_curve, corner.rebound_curve
    zero = R(0.0)

    def law(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        c = -deltaL
        up = pre + kw * c
        up = up + sym.IfThenElse(c > bc, _seg_tree(c - bc, bcv.x, bcv.y, 0, len(bcv.x) - 1), zero)
        up = up - sym.IfThenElse(-c > rc, _seg_tree(-c - rc, rcv.x, rcv.y, 0, len(rcv.x) - 1), zero)
        up = up - _seg_tree(deltaL_t, dc.x, dc.y, 0, len(dc.x) - 1)
        return -up

    return law


def _held_tree(t, dt, vals, lo, hi):
    """The value a per-step pre-step function would hold, ``vals[j]`` for
    ``(j - 1/2) dt <= t < (j + 1/2) dt`` (the pre-step's ``j = int(t / dt + 1/2)``), as a
    balanced IfThenElse tree over the time: the road inside Exudyn's C++ loop."""
    sym = ride_model._esym
    if hi - lo == 1:
        return sym.Real(float(vals[lo]))
    mid = (lo + hi) // 2
    return sym.IfThenElse(t < sym.Real((mid - 0.5) * dt), _held_tree(t, dt, vals, lo, mid),
                          _held_tree(t, dt, vals, mid, hi))


def tree_tyre_law_factory(road_z, road_v, dt):
    """A replacement of ``ride_model._tyre_law`` whose road height and rate are trees of the
    solver's time (one per corner, in the order the model builds its corners)."""
    corners = iter(range(4))
    sym = ride_model._esym
    n = road_z.shape[0]

    def factory(corner, zr_unused, vr_unused):
        i = next(corners)
        kt, ct = sym.Real(float(corner.tyre_rate)), sym.Real(float(corner.tyre_damping))
        d0, zero = sym.Real(float(corner.tyre_deflection_design)), sym.Real(0.0)
        zcol, vcol = road_z[:, i].tolist(), road_v[:, i].tolist()

        def law(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
            zr, vr = _held_tree(t, dt, zcol, 0, n), _held_tree(t, dt, vcol, 0, n)
            comp = d0 + zr - deltaL
            force = kt * comp + ct * (vr - deltaL_t)
            return -sym.IfThenElse(comp > zero, sym.max(zero, force), zero)

        return law

    return factory


@contextlib.contextmanager
def _tyre_law(factory):
    orig = ride_model._tyre_law
    if factory is not None:
        ride_model._tyre_law = factory
    try:
        yield
    finally:
        ride_model._tyre_law = orig


@contextlib.contextmanager
def _suspension_law(law):
    orig = ride_model._suspension_law
    if law is not None:
        ride_model._suspension_law = law
    try:
        yield
    finally:
        ride_model._suspension_law = orig


VARIANTS = {
    # name: (pre-step kind, suspension law, Newton relative tolerance)
    "replica of ride_model.simulate": ("orig", None, 1e-4),
    "A: list pre-step": ("list", None, 1e-4),
    "B: A + IfThenElse laws": ("list", tree_suspension_law, 1e-4),
    "C: B + newton relTol 1e-3": ("list", tree_suspension_law, 1e-3),
    "D: B + newton relTol 1e-2": ("list", tree_suspension_law, 1e-2),
    # the road inside the C++ loop: no Python call per step at all
    "E: road as time trees": ("tree", None, 1e-4),
    "F: E + IfThenElse laws": ("tree", tree_suspension_law, 1e-4),
}


def simulate_variant(rv, road_z, road_v, dt, prestep="orig", law=None, rel_tol=1e-4):
    """``ride_model.simulate`` rebuilt from its pieces, with optional changes."""
    steps = road_z.shape[0] - 1
    build_start = time.perf_counter()
    with _suspension_law(law), _tyre_law(tree_tyre_law_factory(road_z, road_v, dt) if prestep == "tree" else None):
        m = ride_model._Model(rv, q0=rv.q_static)
    simulate_variant.build_time = time.perf_counter() - build_start
    zr, vr = m.road_z, m.road_v
    inv_dt = 1.0 / dt
    last = steps
    if prestep == "orig":
        def pre_step(mbs, t):
            j = int(t * inv_dt + 0.5)
            if j > last:
                j = last
            rz = road_z[j]
            rvv = road_v[j]
            zr[0].SetValue(rz[0]); zr[1].SetValue(rz[1]); zr[2].SetValue(rz[2]); zr[3].SetValue(rz[3])  # noqa: E702
            vr[0].SetValue(rvv[0]); vr[1].SetValue(rvv[1]); vr[2].SetValue(rvv[2]); vr[3].SetValue(rvv[3])  # noqa: E702
            return True
    elif prestep == "tree":
        pre_step = None
    else:  # rows as Python float lists and pre-bound SetValue methods
        rows = np.hstack([road_z, road_v]).tolist()
        s0, s1, s2, s3 = (p.SetValue for p in zr)
        s4, s5, s6, s7 = (p.SetValue for p in vr)

        def pre_step(mbs, t):
            j = int(t * inv_dt + 0.5)
            r = rows[j if j < last else last]
            s0(r[0]); s1(r[1]); s2(r[2]); s3(r[3]); s4(r[4]); s5(r[5]); s6(r[6]); s7(r[7])  # noqa: E702
            return True
    if prestep != "tree":
        pre_step(m.mbs, 0.0)
        m.mbs.SetPreStepUserFunction(pre_step)
    settings = ride_model._settings(dt, steps, ride_model.SolverSettings(newton_relative_tolerance=rel_tol))
    m.mbs.SolveDynamic(settings)
    return ride_model._collect(m, road_z, road_v, dt, "")


# --------------------------------------------------------------------------------------
# the benchmark
# --------------------------------------------------------------------------------------
def bench_event(name, rv, p, args, ivp_events):
    sc = io.load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    dt = sc.time_step
    steps = int(round(sc.duration / dt))
    r = {"event": name, "T": steps * dt, "dt": dt, "steps": steps}

    # Exudyn through simulation.run (everything included)
    wall, ride, times = timed(lambda: simulation.run(rv, sc), args.repeat)
    seat = ride.history["seat_az"]
    r.update(wall=wall, wall_min=min(times), per_s=wall / r["T"], steps_s=steps / wall,
             norm10=wall / steps * 10_000)

    # the same road inputs for everything else
    profile = simulation.build_profile(sc)
    _, z, zd = simulation.corner_inputs(rv, sc, profile)
    r["sim_wall"], _, _ = timed(lambda: ride_model.simulate(rv, z, zd, dt, name), args.repeat)

    # converged reference: Exudyn at dt / ref_factor
    f = args.ref_factor
    sc_ref = replace(sc, time_step=dt / f)
    _, zf, zdf = simulation.corner_inputs(rv, sc_ref, profile)
    ref_h = ride_model.simulate(rv, zf, zdf, dt / f, name)
    ref = ref_h["seat_az"][::f]
    r["ref_rms"] = float(np.sqrt(np.mean(ref ** 2)))
    r["acc"] = rms_err(seat, ref)

    # numba fixed-step RK4 at the event's step (JIT compile excluded)
    if hm.HAVE_NUMBA:
        r["numba"], out, _ = timed(lambda: hm.numba_run(p, z, zd, dt), args.repeat)
        r["x_numba"] = wall / r["numba"]
        r["x_numba_sim"] = r["sim_wall"] / r["numba"]
        r["numba_acc"] = rms_err(out["seat"], ref)
        r["hand_vs_exu"] = rms_err(out["seat"], seat)
        fine = hm.numba_run(p, zf, zdf, dt / f)
        r["hand_vs_exu_fine"] = rms_err(fine["seat"], ref_h["seat_az"])
        # forces too: tyre and damper forces of the fine runs, % of their RMS about the mean
        for key, k in (("tyre", 5), ("damper", 1)):
            a = fine["forces"][:, k, :]
            b = ref_h.corner(f"{key}_force")
            r[f"hand_vs_exu_fine_{key}"] = float(100 * np.sqrt(np.mean((a - b) ** 2))
                                                 / np.sqrt(np.mean((b - b.mean(0)) ** 2)))

    # scipy solve_ivp RK45 rtol 1e-6 (capped simulated time, scaled per simulated second)
    if name in ivp_events:
        cap = min(args.ivp_cap, r["T"])
        atol = np.r_[np.full(7, args.ivp_atol[0]), np.full(7, args.ivp_atol[1])]
        ivp_wall, out, _ = timed(lambda: hm.solve_ivp_run(p, z, zd, dt, t_end=cap, rtol=1e-6, atol=atol),
                                 args.ivp_repeat, warmup=0)
        tt, _, _, _, ivp_seat, nfev = out
        n = len(tt)
        r.update(ivp_T=(n - 1) * dt, ivp_wall=ivp_wall, ivp_per_s=ivp_wall / ((n - 1) * dt), ivp_nfev=nfev,
                 ivp_acc=rms_err(ivp_seat, ref[:n]), ivp_vs_exu=rms_err(ivp_seat, seat[:n]))
        r["x_ivp"] = r["ivp_per_s"] / r["per_s"]
    return r


def run_variants(events, rv, args):
    print("\nSpeed-up study: ride_model.simulate rebuilt from ride_model.py's pieces (solve + outputs, road inputs "
          "given),\nmedian of %d runs; accuracy vs the same converged reference." % args.repeat)
    print(f"{'event':16s} {'variant':28s} {'wall s':>8s} {'10s@1ms s':>9s} {'vs replica':>10s} "
          f"{'seat err %':>10s} {'vs replica %':>12s}")
    for name in events:
        sc = io.load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        dt = sc.time_step
        profile = simulation.build_profile(sc)
        _, z, zd = simulation.corner_inputs(rv, sc, profile)
        _, zf, zdf = simulation.corner_inputs(rv, replace(sc, time_step=dt / args.ref_factor), profile)
        if np.any(z[0]):
            print(f"{name:16s} (skipped: road not flat at t = 0)")
            continue
        ref = ride_model.simulate(rv, zf, zdf, dt / args.ref_factor)["seat_az"][::args.ref_factor]
        official = ride_model.simulate(rv, z, zd, dt)["seat_az"]
        base = None
        # interleave the variants so that machine noise hits them alike
        results = {k: [] for k in VARIANTS}
        seats = {}
        for k, (pre, law, tol) in VARIANTS.items():  # warm-up, and results
            seats[k] = simulate_variant(rv, z, zd, dt, pre, law, tol)["seat_az"]
        for _ in range(args.repeat):
            for k, (pre, law, tol) in VARIANTS.items():
                gc.collect()
                t0 = time.perf_counter()
                simulate_variant(rv, z, zd, dt, pre, law, tol)
                results[k].append(time.perf_counter() - t0)
        for k in VARIANTS:
            w = statistics.median(results[k])
            base = base or w
            note = ""
            if k.startswith("replica"):
                note = "  (bit-identical to ride_model.simulate)" if np.array_equal(seats[k], official) else \
                    f"  (differs from ride_model.simulate by {rms_err(seats[k], official):.2g} %)"
            print(f"{name:16s} {k:28s} {w:8.3f} {w / (len(z) - 1) * 10_000:9.3f} {w / base:10.2f} "
                  f"{rms_err(seats[k], ref):10.3f} {rms_err(seats[k], official):12.2g}{note}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--events", default=",".join(EVENTS), help="comma-separated event names (default: all five)")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per figure, median reported (>= 3; default 5)")
    ap.add_argument("--quick", action="store_true",
                    help="3 repeats, reference at 1/4 step, solve_ivp on belgian_blocks only, capped at 0.5 s")
    ap.add_argument("--vehicle", default=str(ROOT / "vehicles" / "compact_hatchback.yaml"))
    ap.add_argument("--ballast", default="kerb_2front")
    ap.add_argument("--ref-factor", type=int, default=8, help="reference step = event step / this (default 8)")
    ap.add_argument("--ivp-events", default="belgian_blocks,potholes",
                    help="events also run with solve_ivp (default belgian_blocks,potholes)")
    ap.add_argument("--ivp-cap", type=float, default=2.0,
                    help="simulated seconds of each solve_ivp run (default 2; scaled per simulated second)")
    ap.add_argument("--ivp-repeat", type=int, default=3, help="timed solve_ivp runs, median (default 3)")
    ap.add_argument("--ivp-atol", default="1e-9,1e-7",
                    help="solve_ivp atol on positions (m, rad) and velocities (m/s, rad/s) (default 1e-9,1e-7)")
    ap.add_argument("--variants", action="store_true",
                    help="also time variants of ride_model.simulate (speed-up study, see README)")
    ap.add_argument("--strict", action="store_true", help="exit 1 if a target fails")
    args = ap.parse_args(argv)
    if args.quick:
        args.repeat = min(args.repeat, 3)
        args.ref_factor = 4
        args.ivp_events = "belgian_blocks"
        args.ivp_cap = min(args.ivp_cap, 0.5)
        args.ivp_repeat = 1
    try:
        args.ivp_atol = tuple(float(v) for v in args.ivp_atol.split(","))
        assert len(args.ivp_atol) == 2
    except (ValueError, AssertionError):
        ap.error("--ivp-atol wants two numbers, e.g. 1e-9,1e-7")
    if args.repeat < 3:
        ap.error("--repeat must be at least 3 (median of >= 3 runs)")
    events = [e.strip() for e in args.events.split(",") if e.strip()]
    for e in events:
        if not (ROOT / "scenarios" / f"{e}.yaml").is_file():
            ap.error(f"unknown event {e!r} (no scenarios/{e}.yaml)")
    ivp_events = {e.strip() for e in args.ivp_events.split(",") if e.strip()}

    print("rh_exudyn ride benchmark")
    for line in machine_info():
        print("  " + line)
    rv = resolve(io.load_vehicle(args.vehicle), args.ballast)
    p = hm.params(rv)
    print(f"  vehicle : {rv.name}, ballast {rv.ballast}; {args.repeat} timed runs per figure (median) "
          f"after 1 warm-up; reference = Exudyn at 1/{args.ref_factor} of the event step")
    if hm.HAVE_NUMBA:
        print(f"  numba   : JIT compile / cache load {hm.warm_up(p):.2f} s (excluded from timings)")
    else:
        print("  numba   : not installed (pip install -e '.[bench]'); numba columns skipped")

    rows = []
    for e in events:
        print(f"  ... {e}", flush=True)
        rows.append(bench_event(e, rv, p, args, ivp_events))

    def g(r, k, fmt, width):
        return format(r[k], fmt).rjust(width) if k in r else "-".rjust(width)

    print("\nExudyn = simulation.run (road, model build, solve, TimeHistory with all forces); "
          "times are wall seconds")
    hdr = (f"{'event':16s} {'sim s':>5s} {'dt ms':>5s} {'steps':>6s} {'wall s':>7s} {'wall/sim s':>10s} "
           f"{'steps/s':>8s} {'10s@1ms s':>9s} {'seat err%':>9s} {'numba s':>8s} {'x numba':>7s} "
           f"{'ivp s/sim s':>11s} {'ivp/exu':>7s}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(f"{r['event']:16s} {r['T']:5.1f} {r['dt'] * 1e3:5.2f} {r['steps']:6d} {r['wall']:7.3f} "
              f"{r['per_s']:10.4f} {r['steps_s']:8.0f} {r['norm10']:9.3f} {r['acc']:9.3f} "
              f"{g(r, 'numba', '.4f', 8)} {g(r, 'x_numba', '.1f', 7)} {g(r, 'ivp_per_s', '.2f', 11)} "
              f"{g(r, 'x_ivp', '.0f', 7)}")

    print("\nDetails")
    for r in rows:
        line = (f"  {r['event']:16s} Exudyn min {r['wall_min']:.3f} s; simulate() only {r['sim_wall']:.3f} s"
                f" ({r['sim_wall'] / r['wall'] * 100:.0f} % of run)")
        if "numba" in r:
            line += f"; simulate()/numba {r['x_numba_sim']:.1f}x; numba RK4 seat err {r['numba_acc']:.3f} %"
        print(line)
        if "ivp_wall" in r:
            print(f"  {'':16s} solve_ivp RK45 rtol 1e-6, atol {args.ivp_atol[0]:g}/{args.ivp_atol[1]:g}: "
                  f"{r['ivp_T']:.2f} s simulated in {r['ivp_wall']:.2f} s (median of {args.ivp_repeat}, "
                  f"{r['ivp_nfev']} rhs calls), {r['ivp_per_s']:.2f} s per simulated s;\n"
                  f"  {'':16s} seat err vs reference {r['ivp_acc']:.3f} %")

    if hm.HAVE_NUMBA:
        print("\nIndependent check: hand-written model (numba RK4) vs Exudyn, seat acceleration RMS error "
              "in % of Exudyn's RMS")
        print(f"  {'event':16s} {'same step':>10s} {'1/%d step' % args.ref_factor:>10s} "
              f"{'tyre F':>8s} {'damper F':>9s}   (forces: 1/{args.ref_factor} step, % of their RMS about the mean)")
        for r in rows:
            print(f"  {r['event']:16s} {r['hand_vs_exu']:10.3f} {r['hand_vs_exu_fine']:10.4f} "
                  f"{r['hand_vs_exu_fine_tyre']:8.4f} {r['hand_vs_exu_fine_damper']:9.4f}")
        ivp_rows = [r for r in rows if "ivp_vs_exu" in r]
        for r in ivp_rows:
            print(f"  {r['event']:16s} solve_ivp vs Exudyn (first {r['ivp_T']:.1f} s): {r['ivp_vs_exu']:.3f} %")

    # targets
    print("\nTargets (informational%s)" % ("; --strict: exit 1 on FAIL" if args.strict else ""))
    fails = 0

    def target(ok, text):
        nonlocal fails
        fails += not ok
        print(f"  [{pf(ok)}] {text}")

    worst = max(rows, key=lambda r: r["norm10"])
    target(worst["norm10"] <= TARGET_WALL_10S,
           f"10 s event at 1 ms in <= {TARGET_WALL_10S} s wall, outputs included: worst "
           f"{worst['norm10']:.3f} s ({worst['event']}); "
           + ", ".join(f"{r['event']} {r['norm10']:.3f}" for r in rows))
    if hm.HAVE_NUMBA:
        worst = max(rows, key=lambda r: r["x_numba"])
        target(worst["x_numba"] <= TARGET_VS_NUMBA,
               f"within {TARGET_VS_NUMBA:g}x of the numba loop: worst {worst['x_numba']:.1f}x ({worst['event']}); "
               + ", ".join(f"{r['event']} {r['x_numba']:.1f}x" for r in rows))
    else:
        print("  [SKIP] within 6x of the numba loop (numba not installed)")
    bb = [r for r in rows if r["event"] == "belgian_blocks" and "x_ivp" in r]
    if bb:
        target(bb[0]["x_ivp"] >= TARGET_VS_IVP,
               f">= {TARGET_VS_IVP:g}x faster than solve_ivp RK45 rtol 1e-6 on belgian_blocks: {bb[0]['x_ivp']:.0f}x "
               f"(solve_ivp over {bb[0]['ivp_T']:.1f} s, scaled)")
    else:
        print("  [SKIP] solve_ivp target (belgian_blocks not run with solve_ivp)")
    worst = max(rows, key=lambda r: r["acc"])
    target(worst["acc"] <= TARGET_ACCURACY,
           f"seat acceleration within {TARGET_ACCURACY:g} % RMS of the converged reference: worst "
           f"{worst['acc']:.3f} % ({worst['event']})")
    if hasattr(os, "getloadavg"):
        print("  load avg at the end: %.2f %.2f %.2f" % os.getloadavg())

    if args.variants:
        run_variants(events, rv, args)
    return 1 if (args.strict and fails) else 0


if __name__ == "__main__":
    sys.exit(main())
