# The MAP sensor drifts up by 20 kPa per second: the ECU must find it
# implausible against its speed-density estimate from the MAF and set
# MAP_IMPLAUSIBLE, using the estimate for its spark and cam maps.
name: MAP sensor drifting at part load
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 3.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, signal: MAP, kind: drift, rate: 20.0}   # kPa/s
assertions:
  - {name: no DTC before the fault, dtc_not_set: any, from_s: 0.0, to_s: 1.0}
  - {name: MAP_IMPLAUSIBLE within 2 s, dtc: MAP_IMPLAUSIBLE, from_s: 1.0, set_within_s: 2.0}
  - {name: no command fail-safe, no_failsafe: true}
