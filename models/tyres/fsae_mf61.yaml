# The car's tyre: a Magic Formula (MF 6.1) parameter set of a Formula Student tyre.
# Schema cornering-car-tyre/1 (cornering.car.tyre.load_tyre); SI units; Magic Formula names.
#
# Where it comes from. The seed (the UPCT thesis) gives no tyre data. Measured Formula Student
# tyre data (the FSAE Tire Test Consortium's) is licensed to members and may not be published, so
# no fit of it is used. The set below is the "FSAE" example parameter file that ships with MFeval
# (Marco Furlan Tassara, a MATLAB implementation of MF 5.2/6.1/6.2, BSD 3-clause licence,
# copyright (c) 2020 Marco Furlan Tassara; the notice is reproduced in `licence` below), the
# OptimumTire "FSAE" template: a 20.5 x 7.5-10 size (unloaded radius 0.26 m, width 190.5 mm,
# 10 in rim), 85 kPa, a nominal load of 1000 N, a peak friction of about 3 (a belt-test level)
# and round-number shape coefficients. It is chosen because it is the only publicly licensed
# set we found whose size, pressure, nominal load and slip stiffnesses are those of a Formula
# Student tyre; its coefficients are a template, not a measurement, so the car's results are those
# of "a Formula Student tyre of this character", not of a named product. The file is read as MFeval
# reads FITTYP 61 (MF 6.1), steady state: turn slip, moments and pressure change are not
# evaluated (cornering.car.tyre).
#
# Only the force coefficients are copied (every coefficient that enters F_x and F_y; the rest of
# the file, moments, relaxation, structural and contact-patch data, is not used). Our changes are
# the two scaling factors under `scaling` and PKX2, marked in `assumptions`.
schema: cornering-car-tyre/1
name: FSAE MF 6.1 (MFeval example, OptimumTire FSAE template)
provenance: >
  MFeval example tyre property file for an FSAE tyre (FITTYP 61, LONGVL 11.1 m/s, FNOMIN 1000 N,
  UNLOADED_RADIUS 0.26 m, WIDTH 0.1905 m, RIM_RADIUS 0.127 m, INFLPRES = NOMPRES = 85000 Pa,
  VERTICAL_STIFFNESS 200000 N/m), as redistributed in the Open-Grid tyre registry
  (mfeval-example-fsae.tir). Force coefficients copied unchanged, but for the three marked in
  `assumptions`.
licence: >
  Copyright (c) 2020, Marco Furlan Tassara. All rights reserved. Redistribution and use in source
  and binary forms, with or without modification, are permitted provided that the following
  conditions are met: (1) Redistributions of source code must retain the above copyright notice,
  this list of conditions and the following disclaimer. (2) Redistributions in binary form must
  reproduce the above copyright notice, this list of conditions and the following disclaimer in
  the documentation and/or other materials provided with the distribution. (3) Neither the name of
  the copyright holder nor the names of its contributors may be used to endorse or promote products
  derived from this software without specific prior written permission. THIS SOFTWARE IS PROVIDED
  BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS "AS IS" AND ANY EXPRESS OR IMPLIED WARRANTIES ARE
  DISCLAIMED; IN NO EVENT SHALL THE COPYRIGHT OWNER OR CONTRIBUTORS BE LIABLE FOR ANY DAMAGES
  ARISING IN ANY WAY OUT OF THE USE OF THIS SOFTWARE.
fittyp: 61
fnomin_N: 1000.0
nompres_Pa: 85000.0
inflpres_Pa: 85000.0
unloaded_radius_m: 0.26           # the file's; the car model keeps its own 18 in tyre
vertical_stiffness_N_per_m: 200000.0   # the file's (equal to the seed's 200 N/mm)
coefficients:
  # longitudinal, pure slip
  PCX1: 1.5
  PDX1: 2.5
  PDX2: -0.1
  PDX3: 5.0
  PEX1: 0.0
  PEX2: 0.0
  PEX3: 0.0
  PEX4: 0.0
  PKX1: 50.0
  PKX2: 0.0                       # ours (the file's -80.0): see assumptions
  PKX3: 0.0
  PHX1: 0.0
  PHX2: 0.0
  PVX1: 0.0
  PVX2: 0.0
  PPX1: 0.0
  PPX2: 0.0
  PPX3: 0.0
  PPX4: 0.0
  # longitudinal, combined slip
  RBX1: 10.0
  RBX2: 12.0
  RBX3: 0.0
  RCX1: 0.9
  REX1: 0.0
  REX2: 0.0
  RHX1: 0.0
  # lateral, pure slip
  PCY1: 1.3
  PDY1: 3.0
  PDY2: -0.5
  PDY3: 0.0
  PEY1: 0.0
  PEY2: 0.0
  PEY3: 0.0
  PEY4: 0.0
  PEY5: 0.0
  PKY1: -45.0
  PKY2: 2.0
  PKY3: 0.0
  PKY4: 2.0
  PKY5: 0.0
  PKY6: -2.0
  PKY7: 0.0
  PHY1: 0.0
  PHY2: 0.0
  PVY1: 0.0
  PVY2: 0.0
  PVY3: 0.0
  PVY4: 0.0
  PPY1: 0.0
  PPY2: 0.0
  PPY3: 0.0
  PPY4: 0.0
  PPY5: 0.0
  # lateral, combined slip
  RBY1: 4.9
  RBY2: 2.2
  RBY3: 0.0
  RBY4: 0.0
  RCY1: 1.0
  REY1: 0.0
  REY2: 0.0
  RHY1: 0.0
  RHY2: 0.0
  RVY1: 0.0
  RVY2: 0.0
  RVY3: 0.0
  RVY4: 20.0
  RVY5: 2.0
  RVY6: 10.0
scaling:
  LMUX: 0.6
  LMUY: 0.6
assumptions:
  LMUX: >
    ours: the set's peak friction (PDY1 = 3, PDX1 = 2.5) is a belt-test level; a Formula Student car
    on asphalt reaches about 1.5-1.8 g, and belt data is commonly scaled by about 0.6-0.7 for a
    track. 0.6 gives a peak lateral friction of 1.9 at the static loads (1.8 at 1000 N).
  LMUY: "ours, as LMUX (the same factor for both directions)"
  PKX2: >
    ours: the file's PKX2 = -80 makes the longitudinal slip stiffness Fz (PKX1 + PKX2 dfz) vanish
    at 1.625 kN and turn negative above it, inside the file's own load range (FZMAX 2 kN): the
    outer rear wheel of a 1.4 g turn (1.7 kN) would have no traction and a driven wheel would
    spin up. 0 keeps the file's slip stiffness per unit load at the nominal load (50) at every
    load.
