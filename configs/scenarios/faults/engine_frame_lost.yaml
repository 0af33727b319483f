# ENG_Lambda goes missing for 300 ms: ENGINE_FRAME_LOST within 100 ms
# (the other engine frames keep coming, so the watchdog stays quiet).
name: ENG_Lambda lost for 300 ms
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 2.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, until_s: 1.3, frame: ENG_Lambda, kind: drop}
assertions:
  - {name: no DTC before the fault, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: ENGINE_FRAME_LOST within 0.1 s, dtc: ENGINE_FRAME_LOST, from_s: 1.0, set_within_s: 0.1}
  - {name: no command fail-safe, no_failsafe: true}
