# A short closed-loop scenario for the campaign tests: 1 s at part load from
# the settled state, so that a run takes about half a minute in the guest.
name: part load, 1 s (campaign tests)
simulator: ../../../configs/engine_can.yaml
ecu: ../../../configs/ecu/ecu_stub.yaml
initial_state: ../../../configs/states/engine_2500rpm_part_load.json
duration_s: 1.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
assertions:
  - {name: lambda in band, signal: Lambda, within: [0.97, 1.03], from_s: 0.5, to_s: 1.0}
  - {name: no lambda code, dtc_not_set: [LAMBDA_STUCK, LAMBDA_IMPLAUSIBLE], from_s: 0.0, to_s: 1.0}
