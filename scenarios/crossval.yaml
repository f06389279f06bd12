# Cross-validation set: every seed bike at six turns from about 5 to 40 degrees of lean,
# both directions, small and large radii. Speeds are inputs; the simulation's controller
# only knows the target radius and speed.
schema: cornering-scenarios/1
defaults: {dt_s: 0.0005, duration_s: 60, init: guess}
scenarios:
  - {name: m1-r15-v3.5-left, bike: motorcycle1, radius_m: 15, speed_mps: 3.5, turn: left}
  - {name: m1-r100-v13-right, bike: motorcycle1, radius_m: 100, speed_mps: 13, turn: right}
  - {name: m1-r30-v10-left, bike: motorcycle1, radius_m: 30, speed_mps: 10, turn: left}
  - {name: m1-r80-v18-right, bike: motorcycle1, radius_m: 80, speed_mps: 18, turn: right}
  - {name: m1-r40-v16-right, bike: motorcycle1, radius_m: 40, speed_mps: 16, turn: right}
  - {name: m1-r120-v30-left, bike: motorcycle1, radius_m: 120, speed_mps: 30, turn: left}
  - {name: gk-r15-v3.5-left, bike: grand-king, radius_m: 15, speed_mps: 3.5, turn: left}
  - {name: gk-r100-v13-right, bike: grand-king, radius_m: 100, speed_mps: 13, turn: right}
  - {name: gk-r30-v10-left, bike: grand-king, radius_m: 30, speed_mps: 10, turn: left}
  - {name: gk-r80-v18-right, bike: grand-king, radius_m: 80, speed_mps: 18, turn: right}
  - {name: gk-r40-v16-right, bike: grand-king, radius_m: 40, speed_mps: 16, turn: right}
  - {name: gk-r120-v30-left, bike: grand-king, radius_m: 120, speed_mps: 30, turn: left}
  - {name: venox-r15-v3.5-left, bike: venox, radius_m: 15, speed_mps: 3.5, turn: left}
  - {name: venox-r100-v13-right, bike: venox, radius_m: 100, speed_mps: 13, turn: right}
  - {name: venox-r30-v10-left, bike: venox, radius_m: 30, speed_mps: 10, turn: left}
  - {name: venox-r80-v18-right, bike: venox, radius_m: 80, speed_mps: 18, turn: right}
  - {name: venox-r40-v16-right, bike: venox, radius_m: 40, speed_mps: 16, turn: right}
  - {name: venox-r120-v30-left, bike: venox, radius_m: 120, speed_mps: 30, turn: left}
  - {name: gtr-r15-v3.5-left, bike: yamaha, radius_m: 15, speed_mps: 3.5, turn: left}
  - {name: gtr-r100-v13-right, bike: yamaha, radius_m: 100, speed_mps: 13, turn: right}
  - {name: gtr-r30-v10-left, bike: yamaha, radius_m: 30, speed_mps: 10, turn: left}
  - {name: gtr-r80-v18-right, bike: yamaha, radius_m: 80, speed_mps: 18, turn: right}
  - {name: gtr-r40-v16-right, bike: yamaha, radius_m: 40, speed_mps: 16, turn: right}
  - {name: gtr-r120-v30-left, bike: yamaha, radius_m: 120, speed_mps: 30, turn: left}
  - {name: choinori-r15-v3.5-left, bike: choinori, radius_m: 15, speed_mps: 3.5, turn: left}
  - {name: choinori-r100-v13-right, bike: choinori, radius_m: 100, speed_mps: 13, turn: right}
  - {name: choinori-r30-v10-left, bike: choinori, radius_m: 30, speed_mps: 10, turn: left}
  - {name: choinori-r80-v18-right, bike: choinori, radius_m: 80, speed_mps: 18, turn: right}
  - {name: choinori-r40-v16-right, bike: choinori, radius_m: 40, speed_mps: 16, turn: right}
  - {name: choinori-r120-v30-left, bike: choinori, radius_m: 120, speed_mps: 30, turn: left}
