"""``rh-exudyn rsm``: fit a response surface to a results CSV (paper Tables 4 and 5).

Results-CSV columns (owned by :mod:`rh_exudyn.study.results`, see ``docs/doe_rsm.md``):
coded factor columns ``coded_<factor>`` (the noise factor ``coded_ballast``), display
values ``<factor>_<unit>``, an optional ``status`` column (rows not ``ok`` are excluded)
and one column per response (default ``f_optimisation``).  ``--factors`` accepts plain
column names of any CSV (a name ``x`` also finds the column ``coded_x``); names are
reported without the ``coded_`` prefix.
"""

from __future__ import annotations

import sys
from pathlib import Path

from rh_exudyn.errors import SpecError
from rh_exudyn.study import results
from rh_exudyn.study.results import CODED_PREFIX, RESPONSE, STATUS, ResultsTable, read_table
from rh_exudyn.study.rsm import fit
from rh_exudyn.cli._common import dumps


def register(subparsers) -> None:
    """Add the ``rsm`` command to the top-level sub-parsers."""
    parser = subparsers.add_parser(
        "rsm",
        help="fit a response surface (OLS, backward elimination) to a results CSV",
        description=(
            "Fit a response surface in coded units to a results CSV: main effects, all "
            "two-factor interactions (and quadratics when the design has 3+ levels), "
            "backward elimination keeping hierarchy; print the paper's Table 4 "
            "(remaining terms) and Table 5 (accuracy)."
        ),
    )
    add_fit_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the surface as JSON")
    parser.set_defaults(func=run)


def add_fit_arguments(parser) -> None:
    """Arguments shared by ``rsm`` and ``optimise``."""
    parser.add_argument("file", metavar="RESULTS.csv", help="results CSV with a header row")
    parser.add_argument("--response", metavar="NAME", default=RESPONSE,
                        help=f"response column (default: {RESPONSE})")
    parser.add_argument("--factors", metavar="A,B,...",
                        help=f"comma-separated coded factor columns (default: every "
                        f"'{CODED_PREFIX}<factor>' column)")
    parser.add_argument("--alpha", type=float, default=0.05, metavar="P",
                        help="significance level of the elimination (default: 0.05)")


def run(args) -> int:
    """Execute the command for the parsed ``args``; return the exit code."""
    if not 0.0 < args.alpha < 1.0:
        raise SpecError(f"expected 0 < alpha < 1, got {args.alpha:g}", key="--alpha")
    results.check_readable(args.file)
    table = read_table(Path(args.file), args.response, args.factors)
    surface = fit(table, args.alpha)
    warning = results.missing_runs_warning(args.file, table.n_total)
    if warning:
        print(warning, file=sys.stderr)
    if args.json:
        print(dumps(surface_json(surface, table)))
    else:
        print(rows_line(table))
        print(format_surface(surface))
    return 0


# ---------------------------------------------------------------------------- output


def surface_json(surface, table: ResultsTable | None = None) -> dict:
    """The JSON object of a surface (keys documented in ``docs/doe_rsm.md``)."""
    c = surface.curvature
    out = {
        "response": surface.response,
        "factors": list(surface.factors),
        "terms": dict(surface.terms),
        "p_values": dict(surface.p_values),
        "std_errors": dict(surface.std_errors),
        "conf_int": {t: list(v) for t, v in surface.conf_int.items()},
        "r2": surface.r2,
        "r2_adj": surface.r2_adj,
        "r2_pred": surface.r2_pred,
        "residual_df": surface.residual_df,
        "accuracy": dict(surface.accuracy),
        "elimination": list(surface.elimination_log),
        "curvature": None if c is None else {
            "estimate": c.estimate, "std_error": c.std_error, "t": c.t,
            "p_value": c.p_value, "df": c.df, "n_factorial": c.n_factorial,
            "n_centre": c.n_centre, "n_center": c.n_centre, "significant": c.significant},
        "significance": surface.significance,
        "aliased": dict(surface.aliased),
        "alpha": surface.alpha,
        "n_obs": surface.n_obs,
    }
    if table is not None:
        out["rows"] = {"total": table.n_total, "used": int(table.y.size),
                       "excluded": table.n_excluded}
    return out


def rows_line(table: ResultsTable) -> str:
    """One line: file, rows used and excluded."""
    return (f"{table.file}: {table.y.size} of {table.n_total} rows used ({table.n_excluded} "
            f"excluded: {STATUS} != ok), response {table.response}, factors "
            f"{', '.join(table.factors)}")


def format_surface(surface) -> str:
    """Table 4, Table 5, curvature and the elimination steps as text."""
    from rh_exudyn.study.rsm import format_table4, format_table5

    parts = [format_table4(surface), "", format_table5(surface)]
    c = surface.curvature
    if c is not None:
        parts += ["", f"Curvature (centre points): mean(factorial) - mean(centre) = "
                  f"{c.estimate:+.4f}, t = {c.t:.3g}, p = {c.p_value:.3g} ({c.n_centre} "
                  f"centre runs, {c.df} df) -> {'significant' if c.significant else 'not significant'}"]
    if surface.aliased:
        parts += ["", "Not estimable (aliased): " + ", ".join(
            f"{t} = {' + '.join(a) if a else '0'}" for t, a in surface.aliased.items())]
    if surface.elimination_log:
        parts += ["", f"Eliminated ({len(surface.elimination_log)} terms, alpha = "
                  f"{surface.alpha:g}): " + ", ".join(
                      f"{e['term']} (p={e['p_value']:.3g}, {e['method']})"
                      for e in surface.elimination_log)]
    return "\n".join(parts)
