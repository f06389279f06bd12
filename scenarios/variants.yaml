# Rider posture, road inclination and a hub motor, on two bikes with a separable rider body
# (the seed rider, table 5-6), checked with the same tolerances as the flat, neutral cases.
schema: cornering-scenarios/1
defaults: {dt_s: 0.0005, duration_s: 60, init: guess}
scenarios:
  - {name: gk-hangoff-r50-v14, bike: grand-king, radius_m: 50, speed_mps: 14, turn: left, rider: {offset_m: 0.15}}
  - {name: gk-leanin-r50-v14, bike: grand-king, radius_m: 50, speed_mps: 14, turn: right, rider: {lean_deg: 15}}
  - {name: gk-bank8-r60-v16, bike: grand-king, radius_m: 60, speed_mps: 16, turn: left, bank_deg: 8}
  - {name: venox-hangoff-r60-v18, bike: venox, radius_m: 60, speed_mps: 18, turn: right, rider: {offset_m: 0.2, lean_deg: 10}}
  - {name: venox-bank10-r50-v17, bike: venox, radius_m: 50, speed_mps: 17, turn: right, bank_deg: 10}
  - {name: venox-hub-rear-r50-v15, bike: venox, radius_m: 50, speed_mps: 15, turn: left, hub_motor: [rear:15:0.08]}
