"""The vehicle's mechanics, in SI, before any simulation: a vehicle file resolved for one
ballast (installation ratios, wheel rates, tyre rates at pressure, ballast mass
properties, preloads), the corner force laws in numpy and the static equilibrium
(:mod:`rh_exudyn.mechanics.resolve`).  Above the file layer (it reads the declared
vehicle), below the simulation and metrics layers (both models and the analytic metrics
start from it)."""
