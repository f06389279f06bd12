# The Whipple benchmark bicycle (knife-edge wheels, products of inertia on both frames) with the
# seed tyre set: the simulation and the solver must agree on a bicycle too.
schema: cornering-scenarios/1
scenarios:
  - {name: whipple-r20-v5, bike: whipple, radius_m: 20, speed_mps: 5, turn: left}
  - {name: whipple-r40-v10, bike: whipple, radius_m: 40, speed_mps: 10, turn: right}
