# The MAP signal goes out of its DBC range (every bit of its raw value
# set, as a shorted sensor wire reads): MAP_OUT_OF_RANGE, then the
# speed-density estimate stands in for it.
name: MAP sensor out of range at part load
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 2.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, signal: MAP, kind: out_of_range}
assertions:
  - {name: no DTC before the fault, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: MAP_OUT_OF_RANGE within 0.3 s, dtc: MAP_OUT_OF_RANGE, from_s: 1.0, set_within_s: 0.3}
  - {name: lambda held by the fallback, signal: Lambda, within: [0.95, 1.05], from_s: 1.0, to_s: 2.0}
