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
    checks = cg.compare(run)        # the CLI's comparison: held operating point, error budgets
"""

from .common.version import __version__

#: Public names and the module each lives in; imported on first use (PEP 562), so that
#: ``import cornering`` (and every command line start) stays cheap.
_LAZY = {
    **{n: ".api" for n in ("compare", "describe_bike", "format_comparison", "format_steady",
                           "load_bike", "simulate", "solve", "validate", "write_maps",
                           "describe_car", "kinematics", "load_car", "write_kinematics",
                           "stability", "root_locus", "stability_map", "solve_hands_free",
                           "fault_self_test", "envelope", "solve_car", "simulate_car",
                           "write_car_maps", "validate_car_turns", "write_car_turn_report")},
    "Bike": ".bike.params", "known_bikes": ".bike.params",
    "ModelError": ".common.schema", "SteadyResult": ".bike.steady",
}
__all__ = ["load_bike", "solve", "simulate", "compare", "write_maps", "validate",
           "describe_bike", "format_steady", "format_comparison", "known_bikes", "Bike",
           "ModelError", "SteadyResult", "load_car", "describe_car", "kinematics",
           "write_kinematics", "stability", "root_locus", "stability_map", "solve_hands_free",
           "fault_self_test", "envelope", "solve_car", "simulate_car", "write_car_maps",
           "validate_car_turns", "write_car_turn_report", "__version__"]


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'cornering' has no attribute {name!r}")
    import importlib
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
