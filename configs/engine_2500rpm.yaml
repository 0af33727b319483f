# The seed paper's operating point: the partitioned engine on the
# dynamometer at 2500 rpm, part load, relaxed coupling at a 50 us
# communication step, RK4, as fast as possible. Fuel is open loop, set for
# lambda ~1 at this point once the wall film has filled (0.97 after 6 s; at
# the 0.6 s here it is still filling: 1.15). Closed-loop fuel is the ECU's job.
run:
  duration_s: 0.6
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
  every_n_steps: 2     # 100 us, 1.5 CAD: enough for the pressure trace
logging:
  # As fast as possible with a worker on each CPU the logger thread gets
  # only what real-time throttling leaves (5 %): the rings must hold the
  # whole run (12 000 steps; about 25 MB in all).
  ring_capacity: 16384
inputs:
  airpath.throttle_cmd: 12.0       # %: MAP ~0.49 bar
  airpath.wastegate_cmd: 1.0       # open
  airpath.cam_in_cmd: 0.0          # deg advance
  airpath.cam_ex_cmd: 0.0          # deg retard
  crankshaft.speed_setpoint: 2500  # rpm
  crankshaft.load_torque: 0.0      # N m (free mode only)
  cyl1.spark_adv: 25.0             # deg BTDC
  cyl2.spark_adv: 25.0
  cyl3.spark_adv: 25.0
  cyl4.spark_adv: 25.0
  cyl1.fuel_mass: 1.54e-5          # kg per cycle: lambda ~1 here
  cyl2.fuel_mass: 1.54e-5
  cyl3.fuel_mass: 1.54e-5
  cyl4.fuel_mass: 1.54e-5
