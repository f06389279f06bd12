# The Formula Student car of the second seed in steady turns: the pybullet multibody's settled
# state against the nonlinear four-wheel solver (cornering.car.turns), 0.2-1.4 g of lateral
# acceleration at the sprung centre of mass, both directions, two radii (15 m, about the
# skid-pad's, and 30 m). Run by `cornering validate` (all files) or
# `cornering validate scenarios/fs_car.yaml`.
schema: cornering-car-turns/1
defaults: {car: fs-upct, dt_s: 0.0005, duration_s: 60, continuation_s: 4}
scenarios:
  - {name: fs-r15-0.2g-left, radius_m: 15, lateral_g: 0.2, turn: left}
  - {name: fs-r15-0.6g-left, radius_m: 15, lateral_g: 0.6, turn: left}
  - {name: fs-r15-1.0g-left, radius_m: 15, lateral_g: 1.0, turn: left}
  - {name: fs-r15-1.4g-left, radius_m: 15, lateral_g: 1.4, turn: left}
  - {name: fs-r15-0.2g-right, radius_m: 15, lateral_g: 0.2, turn: right}
  - {name: fs-r15-0.6g-right, radius_m: 15, lateral_g: 0.6, turn: right}
  - {name: fs-r15-1.0g-right, radius_m: 15, lateral_g: 1.0, turn: right}
  - {name: fs-r15-1.4g-right, radius_m: 15, lateral_g: 1.4, turn: right}
  - {name: fs-r30-0.2g-left, radius_m: 30, lateral_g: 0.2, turn: left}
  - {name: fs-r30-0.6g-left, radius_m: 30, lateral_g: 0.6, turn: left}
  - {name: fs-r30-1.0g-left, radius_m: 30, lateral_g: 1.0, turn: left}
  - {name: fs-r30-1.4g-left, radius_m: 30, lateral_g: 1.4, turn: left}
  - {name: fs-r30-0.2g-right, radius_m: 30, lateral_g: 0.2, turn: right}
  - {name: fs-r30-0.6g-right, radius_m: 30, lateral_g: 0.6, turn: right}
  - {name: fs-r30-1.0g-right, radius_m: 30, lateral_g: 1.0, turn: right}
  - {name: fs-r30-1.4g-right, radius_m: 30, lateral_g: 1.4, turn: right}
