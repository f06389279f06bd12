# Rider body of the seed thesis, table 5-6 (measured with the Grand King 125). Schema cornering-rider/1.
schema: cornering-rider/1
name: lin-rider
provenance: >
  Lin Yu-Chu seed thesis, table 5-6: m_b = 65 kg; I_xb, I_yb, I_zb = 12.1787, 12.4443, 3.4681 kg m^2;
  b_b = 0.4493 m ahead of the rear contact, h_b = 1.0038 m above ground, l_b = 0 lateral offset.
  Principal axes assumed aligned with the upright body axes (no product of inertia is printed).
mass_kg: 65.0
com: {x_m: 0.4493, z_m: 1.0038}
inertia_kgm2: {frame: body, xx: 12.1787, yy: 12.4443, zz: 3.4681}
# Point the rider leans about when a posture leans the rider relative to the rear frame: on the
# seat below the rider's CoM. Not in the thesis: our assumption (seat 0.25 m below the CoM).
lean_pivot: {x_m: 0.4493, z_m: 0.7538}
