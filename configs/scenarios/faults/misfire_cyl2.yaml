# Cylinder 2 stops burning at 1 s (a dead coil: its charge goes out
# unburned). Its expansion strokes lose their torque, which the ECU must see
# in the crankshaft's speed (CrankAngle and the instantaneous torque of
# ENG_Crank), set MISFIRE naming cylinder 2 and cut that cylinder's fuel;
# the lambda loop then holds the exhaust at the three firing cylinders'
# target and no other code is set.
name: misfire on cylinder 2
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 3.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, input: cyl2.misfire, kind: stuck, value: 1.0}
assertions:
  - {name: no DTC before the fault, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: MISFIRE within 1.2 s, dtc: MISFIRE, from_s: 1.0, set_within_s: 1.2}
  - {name: the misfiring cylinder named (bit 1), signal: MisfireCylinders, within: [2, 2], from_s: 2.3, to_s: 3.0}
  - {name: its fuel cut, signal: FuelMassCyl2, within: [0, 0], from_s: 2.4, to_s: 3.0}
  - {name: no lambda code, dtc_not_set: [LAMBDA_STUCK, LAMBDA_IMPLAUSIBLE], from_s: 0.0, to_s: 3.0}
