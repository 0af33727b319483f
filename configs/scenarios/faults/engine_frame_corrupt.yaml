# ENG_Intake with a wrong checksum for 100 ms, then ENG_Speed with a
# skipping counter: ENGINE_FRAME_CORRUPT, and the bad frames' values are
# not used.
name: corrupted engine frames
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 2.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, until_s: 1.1, frame: ENG_Intake, kind: bad_checksum}
  - {at_s: 1.5, until_s: 1.6, frame: ENG_Speed, kind: skipping_counter}
assertions:
  - {name: no DTC before the fault, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: ENGINE_FRAME_CORRUPT within 0.1 s, dtc: ENGINE_FRAME_CORRUPT, from_s: 1.0, set_within_s: 0.1}
  - {name: lambda unaffected, signal: Lambda, within: [0.97, 1.04], from_s: 1.0, to_s: 2.0}
