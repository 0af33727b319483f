# Cylinder 3's injector is half clogged at 1 s: it delivers half of what the
# ECU commands (its flow at half its rating, open as long). The exhaust
# leans, the lambda trim makes up for it on all cylinders (within its
# 25 % limit) and no lambda code is set.
name: one injector at half flow
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 3.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, input: cyl3.injector_flow_fraction, kind: stuck, value: 0.5}
assertions:
  - {name: lambda back in band within 1.5 s, signal: Lambda, within: [0.97, 1.03], from_s: 2.5, to_s: 3.0}
  - {name: no lambda code, dtc_not_set: [LAMBDA_STUCK, LAMBDA_IMPLAUSIBLE], from_s: 0.0, to_s: 3.0}
