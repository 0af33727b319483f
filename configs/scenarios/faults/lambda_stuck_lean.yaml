# The lambda sensor sticks lean (it reads 1.2 whatever the mixture): the
# ECU's trim runs to its limit and the ECU must set LAMBDA_STUCK and fall
# back to open-loop fuel.
name: lambda sensor stuck lean at part load
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 2.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, signal: Lambda, kind: stuck, value: 1.2}
assertions:
  - {name: no DTC before the fault, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: LAMBDA_STUCK within 1 s, dtc: LAMBDA_STUCK, from_s: 1.0, set_within_s: 1.0}
  - {name: no command fail-safe, no_failsafe: true}
