# FS UPCT 2018 -- cornering car model, schema cornering-car/1.
# Hardpoints are kept exactly as the seed prints them: millimetres, ADAMS/Car global axes (x
# rearward, y to the driver's right, z up), left side (hpl_ = left, hps_ = single, on the
# centreline). The right side is the mirror image (y -> -y). The code converts them to the
# harness's axes (x forward, y left, z up; a half turn about z, not a reflection) and to metres.
# Every number says where it comes from: "seed" (printed in the thesis), "derived" (computed by
# the code from seed values, with the relation named), or "assumption" (not in the seed; the
# reason is given).
schema: cornering-car/1
name: FS UPCT 2018
aliases: [fs-upct, upct, fs_upct]
provenance: >
  Javier Bermejo Gozálvez, "Analysis of suspension of a Formula Student race car by a
  multibody-dynamics simulation software", Trabajo Fin de Grado, Universidad Politécnica de
  Cartagena, January 2018 (read from the project's seed copy, a garbled text extraction that is
  not in this repository). Hardpoint tables (157)-(159) at the document's end; spring test, rates, roll
  stiffness, frequencies and damping in sections (134)-(153).

hardpoints:
  units: mm
  axes: adams
  front:
    # Table (157): front double wishbone, pushrod, bell crank and damper. The seed spells the
    # tie rod's inner point "hpl_tirerod_inner" here and "hpl_tierod_inner" in table (158); both
    # are (-430, -196.5, 38) and are read as one point (the loader checks that they agree).
    suspension:
      hpl_BC_axis:            [-600.0, -220.0, 500.85]
      hpl_BC_center:          [-535.0, -220.0, 490.0]
      hpl_damper_inboard:     [-531.4, -10.34, 541.7]
      hpl_damper_outboard:    [-531.46, -209.37, 559.0]
      hpl_lca_front:          [-677.33, -196.5, 24.55]
      hpl_lca_outer:          [-525.0, -570.0, 71.51]
      hpl_lca_rear:           [-345.78, -196.5, 24.55]
      hpl_prod_inboard:       [-531.41, -330.0, 550.0]
      hpl_prod_outboard:      [-525.0, -570.03, 71.51]
      hpl_ride_height:        [-766.0, -219.1, 21.85]
      hpl_tirerod_inner:      [-430.0, -196.5, 38.0]
      hpl_tierod_outer:       [-430.0, -570.03, 115.0]
      hpl_uca_front:          [-678.7, -223.0, 108.12]
      hpl_uca_outer:          [-518.0, -570.03, 217.17]
      hpl_uca_rear:           [-345.78, -223.0, 108.12]
      hpl_wheel_center:       [-512.0, -600.0, 155.2]
      hps_camber_adj_orient:  [-512.0, 0.0, 27.4]
    # The table after (157): front anti-roll bar (a U-bar about the axis hps_arb_center -
    # hpl_arb_bend, arms to hpl_leaf_link, drop links up to hpl_drop_link on the bell crank).
    anti_roll_bar:
      hpl_arb_bend:           [-450.0, -330.0, 450.0]
      hpl_drop_link:          [-531.4, -330.0, 550.0]
      hpl_leaf_link:          [-531.4, -330.0, 450.0]
      hps_arb_center:         [-450.0, 0.0, 450.0]
    # Table (158): steering. The rack runs along y through hps_pinion_pivot; the column points
    # are kept for the record (the kinematics needs only the rack).
    steering:
      hpl_rack_house_mount:           [-430.0, -196.5, 38.0]
      hpl_tierod_inner:               [-430.0, -196.5, 38.0]
      hps_intermediate_shaft_forward: [-100.0, 0.0, 400.0]
      hps_intermediate_shaft_rearward: [0.0, 0.0, 500.0]
      hps_pinion_pivot:               [-430.0, 0.0, 38.0]
      hps_steering_wheel_center:      [100.0, 0.0, 550.0]
  rear:
    # Table (158, second part): rear double wishbone with a toe link (hpl_tirerod_inner is the
    # toe link's chassis point, fixed: the rear is not steered).
    suspension:
      hpl_BC_axis:            [1070.0, -226.0, 301.4]
      hpl_BC_center:          [1065.87, -226.0, 301.4]
      hpl_damper_inboard:     [1038.86, -18.63, 338.66]
      hpl_damper_outboard:    [1050.0, -224.65, 381.0]
      hpl_lca_front:          [936.6, -188.93, 9.69]
      hpl_lca_outer:          [1041.1, -585.03, 33.18]
      hpl_lca_rear:           [1167.0, -188.93, 9.69]
      hpl_prod_inboard:       [1049.6, -328.2, 338.79]
      hpl_prod_outboard:      [1041.1, -585.03, 33.18]
      hpl_ride_height:        [1000.0, -381.0, 63.5]
      hpl_tirerod_inner:      [1250.0, -188.93, 26.0]
      hpl_tierod_outer:       [1070.0, -585.03, 33.18]
      hpl_uca_front:          [817.2, -208.09, 98.38]
      hpl_uca_outer:          [1050.41, -585.03, 202.32]
      hpl_uca_rear:           [1166.42, -208.09, 98.39]
      hpl_wheel_center:       [1030.4, -600.0, 154.0]
      hps_camber_adj_orient:  [1030.4, 0.0, 51.6]
    anti_roll_bar:            # table (159)
      hpl_arb_bend:           [1150.0, -328.0, 250.0]
      hpl_drop_link:          [1049.6, -328.0, 338.79]
      hpl_leaf_link:          [1049.0, -328.0, 250.0]
      hps_arb_center:         [1150.0, 0.0, 250.0]

# How the parts are joined. The seed names the points but not which body each belongs to; the
# choices below are the usual ADAMS/Car pushrod double-wishbone template's.
topology:
  # hpl_prod_outboard is 0.03 mm (front) and 0 mm (rear) from hpl_lca_outer: the pushrod is
  # taken to sit on the lower wishbone (assumption; on the upright it would change nothing
  # measurable, the points nearly coincide). The drop link's upper end hpl_drop_link is on the
  # bell crank, 0.01 mm (front) and 0.2 mm (rear) from hpl_prod_inboard. The coilover (spring
  # and damper on one axis) runs from hpl_damper_outboard on the bell crank to
  # hpl_damper_inboard on the chassis.
  pushrod_mount: lca

axles:
  front:
    steered: true
    # Static camber and toe: the tables do not give them. hps_camber_adj_orient is not on the
    # spindle line (seen from the wheel centre it lies 12.0 deg below the horizontal at the front,
    # 9.7 deg at the rear: read as a spindle, that would be 12 deg of camber). ADAMS/Car sets
    # static camber and toe as parameters of the template, not as hardpoints. Assumption: zero
    # camber and zero toe, so that the curves show the changes from static.
    static_camber_deg: 0.0        # assumption
    static_toe_deg: 0.0           # assumption (toe-in positive)
    # Rack stroke: not in the seed. Assumption: +/-25 mm (about +/-15 deg at the wheels with
    # these steering arms).
    rack_travel_mm: 25.0          # assumption
    arb_roll_stiffness_Nm_per_deg: 150.0   # seed (142)
    ride_frequency_Hz: 2.5        # seed (139), the design target
    wheel_rate_N_per_mm: 16.842   # seed (139): K_wheel = 4 pi^2 f^2 m
    wheel_hop_Hz: 16.83           # seed (147)
    motion_ratio: 0.510           # seed (140): MR = sqrt(K_wheel / K_spring), from the targets
  rear:
    steered: false
    static_camber_deg: 0.0        # assumption, as at the front
    static_toe_deg: 0.0           # assumption
    arb_roll_stiffness_Nm_per_deg: 50.0    # seed (142)
    ride_frequency_Hz: 2.65       # seed (139)
    # seed (140) prints "23.59 N/mm = 235900 N/m"; 23.59 N/mm is taken (the N/m figure is ten
    # times too large, see inconsistencies).
    wheel_rate_N_per_mm: 23.59
    wheel_hop_Hz: 17.09           # seed (147)
    motion_ratio: 0.604           # seed (140)

spring:
  # Seed (134): a spring test at 30 % and 70 % of the stroke S_n = 122.5 mm,
  # (2572.596 - 2100.563) N / (66.27612 - 58.9788) mm = 64.686 N/mm, printed 64.68.
  rate_N_per_mm: 64.68            # seed (134), the same spring front and rear
  test_force_N: [2100.563, 2572.596]
  test_length_mm: [58.9788, 66.27612]

tyre:
  vertical_stiffness_N_per_mm: 200.0    # seed (146)
  # Not in the seed. The wheel centres sit 155.2 mm (front) and 154.0 mm (rear) above the ADAMS
  # origin: a ground at z = 0 would mean 310 mm tyres, which no Formula Student car runs
  # (16-20.5 in). hpl_ride_height (z = 21.85 front, 63.5 rear) differs between the axles, so it is
  # a chassis reference, not the ground. Assumption: an 18.0 in tyre (the common 18.0x7.5-10
  # size), unloaded radius 228.6 mm. The ground then sits at the wheel centre height less the
  # static loaded radius (unloaded radius less static load / vertical stiffness), averaged over
  # the two axles (the axles differ by 0.4 mm); `cornering show fs-upct` prints what other
  # choices do to the roll centres.
  unloaded_radius_mm: 228.6       # assumption
  # ground_z_mm: -69.3            # give a number to override the derived ground height
  # The force law of the steady turn (issue 15): a Magic Formula file in models/tyres. The seed
  # gives no tyre data. Assumption: an MF 6.1 set of a Formula Student tyre (its provenance,
  # licence and our two scaling factors are in the file). Its own size is not used: the contact
  # geometry stays the 18 in tyre above, the radial rate the seed's 200 N/mm.
  force_law: fsae_mf61            # assumption
  vertical_damping_Ns_per_m: 500.0  # assumption: the multibody's tyre damping (zero when steady)

vehicle:
  # The CoG height: of the sprung mass above the ground (the anti-dive and anti-squat
  # percentages and the steady turn use it).
  cg_height_mm: 300.0             # assumption: not in the seed; a round figure for an FS car
  front_brake_fraction: 0.65      # assumption: not in the seed
  brakes: outboard                # assumption: anti-dive from the contact patch's path
  drive: inboard                  # assumption: a chassis-mounted differential, so anti-squat
                                  # follows the rear wheel centre's path
  # The sprung corner masses follow from the seed's K_wheel = 4 pi^2 f^2 m (68.26 kg front,
  # 85.09 kg rear) and the unsprung corner mass from its wheel-hop relation
  # f = sqrt((K_wheel + K_tyre) / m_u) / (2 pi) (19.39 kg from either axle). Whether they include
  # the driver the seed does not say; assumption: yes (a design-target corner mass).
  driver_included_in_sprung_mass: true   # assumption
  # The steady turn's mass model (issue 15). The sprung mass (4 corners, 306.7 kg) sits at
  # cg_height_mm above the ground, its x placed so that it splits 68.26 / 85.09 kg a corner
  # between the contact patches; every moving part of a corner together weighs the decoded
  # unsprung mass (the upright takes what the wheel and the parts below leave).
  sprung_inertia_kgm2: {xx: 30.0, yy: 110.0, zz: 120.0}   # assumption: a driver and chassis
  wheel_mass_kg: 6.5                    # assumption: a 10 in rim and tyre
  wheel_spin_inertia_kgm2: 0.20         # assumption
  wheel_transverse_inertia_kgm2: 0.12   # assumption
  rack_per_rev_mm: 89.0                 # assumption: a 3.5 in/rev rack (steering-wheel angle)
  # The moving parts' masses: irrelevant to the kinematics rig's poses (a quasi-static drive);
  # in the steady turn (both paths) every part but the upright weighs this, the upright takes the
  # rest of the decoded unsprung mass (upright_and_wheel is the rig's). Assumption: round masses,
  # solid-sphere inertias.
  part_masses_kg:                 # assumption
    upright_and_wheel: 15.0
    lca: 1.0
    uca: 1.0
    tie_rod: 0.3
    pushrod: 0.3
    bell_crank: 0.4
    arb_arm: 0.3
    drop_link: 0.1

seed_values:
  # Printed values the code reproduces where they follow from the model (`cornering show`).
  ride_rate_N_per_mm: {front: 15.53, rear: 21.10}                          # (147)
  roll_stiffness_springs_Nm_per_deg: {front: 211.64, rear: 296.49}         # (141)
  roll_stiffness_total_Nm_per_deg: {front: 361.64, rear: 349.49}           # (142)
  roll_stiffness_arb_total_Nm_per_deg: 222.53                              # (141)
  roll_stiffness_target_Nm_per_deg: {total: 703.10, front: 344.80, rear: 358.30}   # (137)
  weight_split_pct: {front: 49.04, rear: 50.96}                           # (138)
  load_transfer_N_per_g: {front: 454.81, rear: 447.89}                    # (142)
  critical_damping_sprung_Ns_per_mm: {front: 1.7825, rear: 2.25}          # (148)
  critical_damping_unsprung_Ns_per_mm: {front: 4.09, rear: 4.16}          # (148)
  damping_Ns_per_mm:                                                      # (152)
    low_speed_compression: {front: 7.128, rear: 7.2}
    high_speed_compression: {front: 3.68, rear: 3.32}
    low_speed_rebound: {front: 10.69, rear: 10.8}
    high_speed_rebound: {front: 5.52, rear: 4.98}

inconsistencies:
  - "(140) prints the rear wheel rate as 23.59 N/mm and as 235900 N/m: the N/m figure is ten times too large."
  - "(138) splits the roll stiffness 49.04 / 50.96 % front/rear, but the sprung corner masses that the frequency targets imply (68.26 / 85.09 kg) split 44.5 / 55.5 % (45.6 / 54.4 % with the unsprung masses)."
  - "(140) the motion ratios 0.510 / 0.604 are sqrt(K_wheel / K_spring) of the frequency targets, not the geometry's; the hardpoints give other values (cornering show fs-upct)."
  - "(142) the rear total roll stiffness is printed 349.49 N m/deg, but springs 296.49 + bar 50 = 346.49."
  - "(141) the bars' share is printed 222.53 N m/deg, but target 703.10 - springs (211.64 + 296.49) = 194.97, and the chosen bars give 150 + 50 = 200."
  - "(137) the rear roll-stiffness target is printed as K_total (100 - N2)/100, but its value 358.30 is K_total N2/100."
  - "(141) 296.49 N m/deg for the rear springs needs a wheel rate of 23.594 N/mm (the unrounded 4 pi^2 f^2 m); the printed 23.59 gives 296.44."
  - "(148) the sprung critical damping 1.7825 / 2.25 N s/mm does not follow from 2 sqrt(K_ride m_s) with the sprung corner masses (2.06 / 2.68 N s/mm); it implies 51.1 / 60.0 kg."
  - "(139)/(147) the sprung masses come from K_wheel = 4 pi^2 f^2 m, but (147) defines the ride frequency with the ride rate, which gives 2.40 / 2.51 Hz for those masses, not 2.5 / 2.65."
  - "(134) the spring test gives 64.686 N/mm, printed 64.68 (truncated, not rounded)."
  - "Tables: the wheel centres sit at z = 155.2 / 154.0 mm, so a ground at the origin would mean 310 mm tyres."
  - "Tables: hps_camber_adj_orient is not on the spindle line, so static camber and toe are not given."
  - "Tables: the rear toe link's chassis point (z = 26.0) sits 16.3 mm above the lower wishbone's pivot line (z = 9.69) while its outer point is level with the lower ball joint (z = 33.18): the rear toes in by about 2 deg over 25 mm of bump (and out in rebound; cornering show fs-upct gives the figures), where a chassis point at the pivot line's height would give none. A transcription slip (26.0 for 9.69?) or a design trait; the seed does not say."
