# A charge-air hose comes off (a 150 mm2 leak from the charge-air cooler,
# ~14 mm across) at 0.5 s, before a tip-in to full load at 1 s. With the
# wastegate shut the turbocharger cannot reach the 160 kPa target (boost
# levels off near 120 kPa), so the ECU must set BOOST_DEVIATION after its
# 3 s debounce and go to boost limp-home (wastegate commanded open, no boost
# target). The leak is after the MAF: the ECU meters air that never reaches
# the cylinders, so the mixture runs rich until the lambda trim is at its
# limit (LAMBDA_STUCK, open-loop fuel) and MAP reads far below what the MAF
# implies (MAP_IMPLAUSIBLE): the codes a real MAF-based ECU sets for it.
name: boost leak at a tip-in
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 5.0
profiles:
  pedal_pct: [[0, 20], [1.0, 20], [1.0, 100]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 0.5, input: airpath.boost_leak_area, kind: stuck, value: 1.5e-4}   # m2
assertions:
  - {name: no DTC before the tip-in, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: BOOST_DEVIATION within 4.5 s of the tip-in, dtc: BOOST_DEVIATION, from_s: 1.0, set_within_s: 4.5}
  - {name: the trim at its limit (rich) within 2.5 s, dtc: LAMBDA_STUCK, from_s: 1.0, set_within_s: 2.5}
  - {name: boost never reaches its target, signal: BoostPressure, within: [90, 145], from_s: 1.0, to_s: 5.0}
  - {name: limp-home with the wastegate open, signal: WastegateCmd, within: [100, 100], from_s: 4.6, to_s: 5.0}
