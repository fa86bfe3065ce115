"""Production tolerances: surface Monte Carlo against closed forms and the robust optimum on a
planted surface (no simulation).  Reading and checking the ``tolerances`` section is the schema
layer's (tests/test_schema.py); the one-line errors through the commands: tests/test_analyses_cli.py."""

import numpy as np
import pytest

from rh_exudyn.files.spec import Tolerance
from rh_exudyn.study.factors import Factor
from rh_exudyn.study.robustness import distribution, robust_optimum
from rh_exudyn.study.rsm import fit_surface

# a spring 18-22 N/mm (SI: N/m) and a pressure 26-34 psi (SI: Pa), as in the paper's Table 2
PSI = 6894.757293168361
FACTORS = (Factor(name="u", parameter="front.spring.rate", low=18e3, high=22e3, unit="N/mm", display_scale=1e3),
           Factor(name="v", parameter="front.tyre.pressure", low=26 * PSI, high=34 * PSI, unit="psi",
                  display_scale=PSI))


def parse(raw):
    """Tolerances as the schema layer gives them (``Study.tolerances``): SI natural units."""
    by = {f.name: f for f in FACTORS}
    out = []
    for t in raw:
        value = t["value"]
        if value.endswith("%"):
            number = float(value[:-1]) / 100 * abs(by[t["factor"]].mid)  # % of the centre value
        else:
            number = float(value.split()[0]) * (PSI if value.endswith("psi") else 1e3)  # psi or N/mm
        out.append(Tolerance(factor=t["factor"], value=number, distribution=t.get("distribution", "normal")))
    return tuple(out)


def linear_surface():
    # exact y = 5 + 0.5 u - 0.2 v + 0.3 n (n the noise at +-1)
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (30, 3))
    X[:, 2] = np.sign(X[:, 2])
    return fit_surface((X, 5 + 0.5 * X[:, 0] - 0.2 * X[:, 1] + 0.3 * X[:, 2]), "y", ["u", "v", "ballast"])


def test_surface_monte_carlo_matches_the_closed_form():
    s = linear_surface()
    tols = parse([{"factor": "u", "value": "5 %", "distribution": "uniform"},
                  {"factor": "v", "value": "1 psi", "distribution": "normal"}])
    d = distribution(s, {"u": 0.0, "v": 0.0}, FACTORS, tols, level_names=["kerb", "gvm"], reference=5.0, n=200000)
    # at the centre: u = 20 N/mm +- 1 N/mm uniform = +-0.5 coded -> std 0.5 * 0.5 / sqrt(3);
    # v sigma 1 psi = 0.25 coded -> std 0.2 * 0.25; independent, so they add in variance
    std = np.hypot(0.5 * 0.5 / np.sqrt(3), 0.2 * 0.25)
    m = d.mean_over_noise
    assert m["mean"] == pytest.approx(5.0, abs=0.003)
    assert m["std"] == pytest.approx(std, rel=0.01)
    assert m["prob_below"] == pytest.approx(0.5, abs=0.01)  # symmetric about the reference
    assert d.per_noise["gvm"]["mean"] == pytest.approx(5.3, abs=0.003)
    assert d.per_noise["kerb"]["std"] == pytest.approx(std, rel=0.01)
    # only the normal scatter of v (sigma 0.25 coded) leaves the box: P(|z| > 4) = 6.3e-5
    assert d.outside_box < 3e-4


def test_robust_optimum_matches_the_closed_form():
    # y = 6 + u + 0.2 v + 0.8 u v: the nominal optimum is the vertex (1, 1) at 8.0.  u scatters
    # uniformly by +-10 % of its centre 20 N/mm = +-2 N/mm = +-1 coded: y(u + d) = y(u) + (1 + 0.8 v) d,
    # so mean = y(u, v) and std = |1 + 0.8 v| / sqrt(3) exactly.  With k = 3, at u = 1:
    # mean - 3 std = 7 + v - sqrt(3) (1 + 0.8 v) = 5.268 - 0.386 v, largest at v = -1 (5.654):
    # the robust optimum gives up 2.0 of nominal performance (8.0 -> 6.0) for less scatter
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (40, 3))
    X[:, 2] = np.sign(X[:, 2])
    s = fit_surface((X, 6 + X[:, 0] + 0.2 * X[:, 1] + 0.8 * X[:, 0] * X[:, 1]), "y", ["u", "v", "ballast"])
    tols = parse([{"factor": "u", "value": "10 %", "distribution": "uniform"}])
    ro = robust_optimum(s, FACTORS, tols, k=3.0, n=20000, starts=[{"u": 1.0, "v": 1.0}])
    assert ro.coded["u"] == pytest.approx(1.0, abs=1e-6)
    assert ro.coded["v"] == pytest.approx(-1.0, abs=1e-6)
    assert ro.value == pytest.approx(7 - 1 - np.sqrt(3) * 0.2, rel=0.01)  # Monte Carlo std of 20000 samples
    assert ro.nominal == pytest.approx(6.0, abs=1e-9)
    assert ro.std == pytest.approx(0.2 / np.sqrt(3), rel=0.01)


def test_the_tolerance_plot_takes_a_sample_that_failed_at_every_level_without_a_warning(tmp_path):
    """A tolerance sample outside the tyre tables fails at both ballasts: its mean is NaN
    (not plotted), never a numpy 'Mean of empty slice' warning on the console."""
    import warnings
    from types import SimpleNamespace

    from rh_exudyn.report.analyses import TOLERANCE_PLOT, tolerance_plot

    stage = SimpleNamespace(simulated={"optimum": np.array([[7.0, 7.2], [np.nan, np.nan], [6.9, np.nan]])},
                            distributions={"optimum": SimpleNamespace(samples=np.linspace(6.8, 7.3, 200))},
                            record={"reference": 5.8})
    study = SimpleNamespace(response="f_optimisation", noise_name="ballast", noise_levels=("kerb", "gvm"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert tolerance_plot(tmp_path, study, stage) == TOLERANCE_PLOT
    assert (tmp_path / TOLERANCE_PLOT).stat().st_size > 1000
