"""cornering: motorcycle steady-state cornering, computed twice and cross-checked.

The analytic side (:mod:`cornering.bike.steady`) solves the nonlinear equilibrium of a steady turn;
the multibody side (:mod:`cornering.bike.simulation`) integrates the same bike in pybullet with a
closed-loop rider. Both share only the parameter loading (:mod:`cornering.bike.params`), the tyre law
(:mod:`cornering.bike.tyre`) and the torus contact geometry (:mod:`cornering.common.contact`).

Quick use (SI units in and out)::

    import cornering as cg
    bike = cg.load_bike("venox")
    turn = cg.solve(bike, radius=50, speed=20)
    run = cg.simulate(bike, radius=50, speed=20)
    checks = cg.compare(run, turn)
"""

from .api import (compare, describe_bike, format_comparison, format_steady, load_bike,
                  simulate, solve, validate, write_maps)
from .api import describe_car, kinematics, load_car, write_kinematics
from .api import (simulate_car, solve_car, validate_car_turns, write_car_maps,
                  write_car_turn_report)
from .bike.params import Bike, ModelError, known_bikes
from .bike.steady import SteadyResult

from .common.version import __version__
__all__ = ["load_bike", "solve", "simulate", "compare", "write_maps", "validate",
           "describe_bike",
           "format_steady", "format_comparison", "known_bikes", "Bike", "ModelError",
           "SteadyResult", "load_car", "describe_car", "kinematics", "write_kinematics",
           "solve_car", "simulate_car", "write_car_maps", "validate_car_turns",
           "write_car_turn_report"]
