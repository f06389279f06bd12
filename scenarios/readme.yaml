# The README's main job: Venox 250, R = 50 m, V = 20 m/s (about 43.5 degrees of lean).
schema: cornering-scenarios/1
scenarios:
  - {name: venox-r50-v20-left, bike: venox, radius_m: 50, speed_mps: 20, turn: left}
