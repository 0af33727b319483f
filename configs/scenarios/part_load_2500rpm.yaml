# A short check of the closed loop: 3 s at part load, 2500 rpm. Also what
# the tests run without an ECU (the fail-safes must engage) and with the
# simulator killed (the ECU's watchdog must trip).
name: part load at 2500 rpm
simulator: ../engine_can.yaml
ecu: ../ecu/ecu_stub.yaml
duration_s: 3.0
profiles:
  pedal_pct: [[0, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]
assertions:
  - name: lambda at part load
    signal: Lambda
    within: [0.97, 1.03]
    from_s: 2.0
    to_s: 3.0
  - name: deadline overruns below 1 % of steps
    overruns_below: 0.01
  - name: no command fail-safe
    no_failsafe: true
