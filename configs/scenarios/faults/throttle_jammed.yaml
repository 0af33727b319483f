# The throttle jams where it is at 1 s; the driver tips in at 1.5 s. The
# engine's torque must stay at part load (what the ECU commands does not
# reach the throttle), and nothing goes to a fail-safe.
name: throttle jammed before a tip-in
simulator: ../../engine_can.yaml
ecu: ../../ecu/ecu_stub.yaml
initial_state: ../../states/engine_2500rpm_part_load.json
duration_s: 2.5
profiles:
  pedal_pct: [[0, 20], [1.5, 20], [1.5, 60]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
faults:
  - {at_s: 1.0, command: ThrottleCmd, kind: stuck}
assertions:
  - {name: throttle stays where it jammed, signal: ThrottlePos, within: [11.0, 13.0], from_s: 1.5, to_s: 2.5}
  - {name: no command fail-safe, no_failsafe: true}
