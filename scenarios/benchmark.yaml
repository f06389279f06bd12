# The Whipple benchmark bicycle (Meijaard et al. 2007; models/bikes/benchmark_bicycle.yaml).
# With its own ideal tyres (rolling without slip; the simulation runs very stiff tyres with a
# lagged lateral force), and with the seed's Magic Formula tyres: the simulation and the solver
# must agree on a bicycle too. 5 m/s lies in the benchmark's self-stable range (4.29-6.02 m/s),
# 10 m/s above its capsize speed.
schema: cornering-scenarios/1
scenarios:
  - {name: benchmark-r20-v5, bike: benchmark-bicycle, radius_m: 20, speed_mps: 5, turn: left}
  - {name: benchmark-r40-v10, bike: benchmark-bicycle, radius_m: 40, speed_mps: 10, turn: right}
  - {name: benchmark-mf-r20-v5, bike: benchmark-bicycle, radius_m: 20, speed_mps: 5, turn: left,
     tyre: magic-formula}
  - {name: benchmark-mf-r40-v10, bike: benchmark-bicycle, radius_m: 40, speed_mps: 10,
     turn: right, tyre: magic-formula}
