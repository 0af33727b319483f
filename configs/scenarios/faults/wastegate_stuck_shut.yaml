# The wastegate sticks shut at 0.5 s, before a tip-in to full load at 1 s:
# until boost passes its 160 kPa target (~3 s later: the turbocharger's
# spool-up, as with a working wastegate) nothing is wrong to see; then it
# overshoots (15 kPa over at ~4.6 s) and the ECU must set BOOST_DEVIATION
# and go to boost limp-home (wastegate commanded open, no boost target).
name: wastegate stuck shut at a tip-in
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 6.0
profiles:
  pedal_pct: [[0, 20], [1.0, 20], [1.0, 100]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 0.5, command: WastegateCmd, kind: stuck, value: 0.0}
assertions:
  - {name: no DTC before the fault acts, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: BOOST_DEVIATION within 4.5 s of the tip-in, dtc: BOOST_DEVIATION, from_s: 1.0, set_within_s: 4.5}
