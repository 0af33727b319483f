# The default closed-loop scenario (tools/main.sh, the main job): the engine on
# the dynamometer at 2500 rpm, part load, a tip-in to full load, a
# tip-out. The stub ECU closes the loop over CAN; the assertions are judged
# on the decoded bus traffic and the simulator's report.
name: tip-in to full load and tip-out at 2500 rpm
simulator: ../engine_can.yaml
ecu: ../ecu/ecu_stub.yaml
initial_state: ../states/engine_2500rpm_part_load.json  # settled at part load: tools/make_states.sh
duration_s: 20.0
profiles:                      # [simulated s, value]; two points at one time make a step
  pedal_pct: [[0, 20], [7, 20], [7, 100], [14, 100], [14, 20], [20, 20]]
  speed_rpm: [[0, 2500]]
  load_Nm: [[0, 0]]            # the dynamometer holds the speed
assertions:
  - name: lambda at part load
    signal: Lambda
    within: [0.98, 1.02]
    from_s: 5.0
    to_s: 7.0
  - name: lambda within 1.0 s after the tip-in
    signal: Lambda
    within: [0.98, 1.02]
    from_s: 8.0
    to_s: 14.0
  # The wastegate stays shut during the whole spool-up, so this time is
  # the turbocharger's (its inertia, configs/params/engine.yaml), not the
  # controller's: 2.2 s measured (docs/closed-loop.md).
  - name: boost reaches 90 % of its 160 kPa target within 2.5 s
    signal: BoostPressure
    reaches: 144.0
    from_s: 7.0
    to_s: 9.5
  - name: full-load torque
    signal: TorqueBrake
    reaches: 250.0
    from_s: 7.0
    to_s: 14.0
  # After the tip-out the boost volume empties through the closing throttle
  # for seconds; lambda dips to ~0.965 for 0.3 s and is back in band 1.2 s
  # after the tip-out (docs/closed-loop.md).
  - name: lambda within 1.5 s after the tip-out
    signal: Lambda
    within: [0.98, 1.02]
    from_s: 15.5
    to_s: 20.0
  - name: deadline overruns below 1 % of steps
    overruns_below: 0.01
  - name: no command fail-safe
    no_failsafe: true
  - name: no diagnostic trouble code
    dtc_not_set: any
    from_s: 0.0
    to_s: 20.0
