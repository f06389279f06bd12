# Whipple-Carvallo benchmark bicycle -- cornering bike model, schema cornering-bike/1.
# Meijaard, Papadopoulos, Ruina, Schwab (2007), Proc. R. Soc. A 463, table 1; values as in
# shared/docs/references.md. It shows that the schema holds any two-wheeler: knife-edge wheels
# (torus radius = wheel radius), given wheel masses and inertias, wheels not included in the
# frame tables, products of inertia on both assemblies.
# Axes: the benchmark uses x forward, y right, z down; ours are x forward, y left, z up (a half
# turn about x): heights are -z, and the xz products of inertia change sign (xy too; yz stays).
schema: cornering-bike/1
name: Whipple benchmark bicycle
aliases: [whipple, benchmark, meijaard]
provenance: >
  Meijaard et al. 2007, benchmark bicycle (table 1). The benchmark's wheels roll without slip
  and have no tyre law; here they get the seed's motorcycle tyre set (an assumption of this
  file), so turns include small slip angles. The rider is rigid in the rear frame B.
geometry:
  wheelbase_m: 1.02
  # trail c = 0.08 m on the ground, steer axis tilt lambda = pi/10 from the vertical:
  # normal trail = c cos(lambda) = 0.0760845 m
  normal_trail_m: 0.07608452130361228
  caster_deg: 18.0
wheels:
  front:
    radius_m: 0.35
    torus_radius_m: 0.35           # knife edge: crown radius 0
    spin_inertia_kgm2: 0.28        # I_Fyy
    mass_kg: 3.0                   # m_F
    transverse_inertia_kgm2: 0.1405  # I_Fxx
    tyre: seed-mf/front
  rear:
    radius_m: 0.3
    torus_radius_m: 0.3
    spin_inertia_kgm2: 0.12        # I_Ryy
    mass_kg: 2.0                   # m_R
    transverse_inertia_kgm2: 0.0603  # I_Rxx
    tyre: seed-mf/rear
front_assembly:                    # handlebar and fork H, wheel excluded
  includes_wheel: false
  mass_kg: 4.0
  com: {x_m: 0.9, z_m: 0.7}        # x_H, -z_H
  inertia_kgm2: {frame: body, xx: 0.05892, yy: 0.06, zz: 0.00708, xz: 0.00756}   # I_Hxz = -0.00756 in z-down axes
rear_assembly:                     # rear body and frame B with the rider, wheel excluded
  includes_wheel: false
  includes_rider: true             # rigid in B; no separable rider body
  mass_kg: 85.0
  com: {x_m: 0.3, z_m: 0.9}        # x_B, -z_B
  inertia_kgm2: {frame: body, xx: 9.2, yy: 11.0, zz: 2.8, xz: -2.4}              # I_Bxz = 2.4 in z-down axes
corrections:
  policy: none                     # the benchmark's bodies are physical as published
