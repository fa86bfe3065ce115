"""The trade-off front on planted two-objective surfaces (no simulation)."""

import numpy as np
import pytest

from rh_exudyn.errors import SpecError
from rh_exudyn.study.pareto import front, nondominated, select, weighted
from rh_exudyn.study.rsm import fit_surface

A, B = -0.5, 0.5  # the two objectives' own optima along u


@pytest.fixture(scope="module")
def surfaces():
    """Exact quadratic data: f1 = 5 - (u - A)^2 - v^2 + 0.2 n, f2 = 5 - (u - B)^2 - v^2 - 0.1 n
    (n the two-level noise).  Known front (closed form): v = 0, u in [A, B],
    f1 = 5 - (u - A)^2, f2 = 5 - (u - B)^2 in the mean over n."""
    rng = np.random.default_rng(1)
    X = rng.uniform(-1, 1, (80, 3))
    X[:, 2] = np.sign(X[:, 2])
    f1 = 5 - (X[:, 0] - A) ** 2 - X[:, 1] ** 2 + 0.2 * X[:, 2]
    f2 = 5 - (X[:, 0] - B) ** 2 - X[:, 1] ** 2 - 0.1 * X[:, 2]
    names = ["u", "v", "ballast"]
    return (fit_surface((X, f1), "f_ride", names, quadratic=True),
            fit_surface((X, f2), "f_handling", names, quadratic=True))


def test_front_matches_the_closed_form(surfaces):
    fr = front(*surfaces, "ballast", n_weights=11)
    assert len(fr.points) == 11  # one distinct point per weight on a strictly convex front
    for p in fr.points:
        u, v = p.coded["u"], p.coded["v"]
        assert A - 1e-6 <= u <= B + 1e-6
        assert v == pytest.approx(0.0, abs=1e-6)
        assert p.f_ride == pytest.approx(5 - (u - A) ** 2, abs=1e-6)
        assert p.f_handling == pytest.approx(5 - (u - B) ** 2, abs=1e-6)
        # maximiser of w f1 + (1 - w) f2: u = w A + (1 - w) B (derivative set to 0); the end weights
        # are nudged 1e-4 inside [0, 1], which moves u by 1e-4 (B - A)
        assert u == pytest.approx(p.weight * A + (1 - p.weight) * B, abs=1.01e-4)
    # per noise level: f_ride moves by +-0.2 with the noise
    p = fr.points[0]
    assert p.f_ride_per_noise["ballast=1"] - p.f_ride_per_noise["ballast=-1"] == pytest.approx(0.4, abs=1e-9)
    # a convex front: random designs lie below its polyline, up to the chord error of the sweep
    # (sag of a chord of length L on a curve of curvature kappa: L^2 kappa / 8; here L <= 0.2,
    # kappa <= 2 (f = 5 - (u - A)^2 has f'' = -2), so < 0.01)
    assert 0.0 <= fr.gap < 0.01
    # sorted by f_ride and non-dominated
    r = [p.f_ride for p in fr.points]
    assert r == sorted(r)
    assert nondominated(np.array([[p.f_ride, p.f_handling] for p in fr.points])).all()


def test_weighted_surface_is_the_weighted_sum(surfaces):
    s = weighted(*surfaces, 0.3)
    x = np.array([[0.2, -0.4, 1.0], [-0.7, 0.1, -1.0]])
    np.testing.assert_allclose(s.predict(x), 0.3 * surfaces[0].predict(x) + 0.7 * surfaces[1].predict(x))


def test_nondominated_and_select():
    F = np.array([[1, 5], [2, 4], [2, 3], [3, 1], [0, 0], [3, 1]])
    # [2, 3] is dominated by [2, 4]; [0, 0] by all; the repeated [3, 1] points do not dominate each other
    assert nondominated(F).tolist() == [True, True, False, True, False, True]
    pts = list(range(10))
    assert select(pts, 5) == [0, 2, 4, 7, 9]  # spread, both ends kept
    assert select(pts[:3], 5) == [0, 1, 2]


def test_bad_sweep(surfaces):
    with pytest.raises(SpecError):
        front(*surfaces, "ballast", n_weights=1)
