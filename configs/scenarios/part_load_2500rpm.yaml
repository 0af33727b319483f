# A short check of the closed loop: 3 s at part load, 2500 rpm. Also what
# the tests run without an ECU (the fail-safes must engage) and with the
# simulator killed (the ECU's watchdog must trip).
name: part load at 2500 rpm
simulator: ../engine_can.yaml
ecu: ../ecu/ecu_stub.yaml
initial_state: ../states/engine_2500rpm_part_load.json  # settled at part load: tools/make_states.sh
duration_s: 3.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
assertions:
  # From the warm state the loop is closed from the first tick: lambda
  # leans to ~1.03 only while the ECU's trim integrates to its settled +4 %.
  - name: lambda from the start, a warm engine
    signal: Lambda
    within: [0.97, 1.04]
    from_s: 0.1
    to_s: 2.0
  - name: lambda at part load
    signal: Lambda
    within: [0.97, 1.03]
    from_s: 2.0
    to_s: 3.0
  - name: deadline overruns below 1 % of steps
    overruns_below: 0.01
  - name: no command fail-safe
    no_failsafe: true
  - name: no diagnostic trouble code
    dtc_not_set: any
    from_s: 0.0
    to_s: 3.0
