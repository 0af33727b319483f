# Full load at 3000 rpm on the dynamometer: the full-load actuator
# calibration (wide-open throttle, wastegate for ~1.8 bar MAP, knock-limited
# spark), partitioned, relaxed at 50 us, RK4. Fuel is open loop, set for
# lambda ~1 at this point (closed-loop fuel is the ECU's job). The turbo
# needs ~5 s to settle from the initial state.
run:
  duration_s: 6.0
  mode: afap
model:
  name: engine
  parameters: params/engine.yaml
  layout: partitioned
executive:
  communication_step_s: 50.0e-6
  coupling: relaxed
  workers:
    - {cpu: 0, partitions: [airpath, cyl1]}
    - {cpu: 1, partitions: [cyl2, cyl3, cyl4]}
solver:
  method: rk4
  step_s: 50.0e-6
trace:
  every_n_steps: 4
logging:
  # 120 000 steps as fast as possible, a worker on each CPU: one record
  # every 10 steps (0.5 ms, 9 CAD) so that the rings hold the run.
  every_n_steps: 10
  ring_capacity: 16384
inputs:
  airpath.throttle_cmd: 100.0      # %
  airpath.wastegate_cmd: 0.13      # calibrated: ~1.8 bar MAP, ~300 N m
  airpath.cam_in_cmd: 0.0          # deg advance
  airpath.cam_ex_cmd: 0.0          # deg retard
  crankshaft.speed_setpoint: 3000  # rpm
  crankshaft.load_torque: 0.0      # N m (free mode only)
  cyl1.spark_adv: 17.0             # deg BTDC, knock-limited
  cyl2.spark_adv: 17.0
  cyl3.spark_adv: 17.0
  cyl4.spark_adv: 17.0
  cyl1.fuel_mass: 6.09e-5          # kg per cycle: lambda ~1 here
  cyl2.fuel_mass: 6.09e-5
  cyl3.fuel_mass: 6.09e-5
  cyl4.fuel_mass: 6.09e-5
