"""rh-exudyn: concurrent ride and handling optimisation of passenger-car suspensions.

The package owns a 7-DOF vertical vehicle built in Exudyn (``ride_model``), proving-ground
roads (``road``), ISO 2631-1 comfort processing (``comfort``), ride features and grades
(``ride``), analytic handling metrics (``handling``), scoring (``scoring``) and the
DOE / response-surface study.  SI units inside; engineering units only at the edges.
"""

__version__ = "0.1.0"
