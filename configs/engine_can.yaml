# The engine on CAN: the partitioned engine at 2500 rpm on the dynamometer,
# in real time at a 50 us communication step, its I/O as the frames of
# configs/engine.dbc on vcan0 (configs/can/engine_bindings.yaml says which
# port each signal carries). The ECU's commands replace the `inputs:` below
# from its first frame on; if it stays silent, the fail-safes engage after
# the timeout. The ECU is `ecu-stub` or your own controller on vcan0.
run:
  duration_s: 20.0
  mode: realtime
model:
  name: engine
  parameters: params/engine.yaml
  layout: partitioned
executive:
  communication_step_s: 50.0e-6
  coupling: relaxed
  priority: 80
  workers:
    - {cpu: 0, partitions: [airpath, cyl1]}
    - {cpu: 1, partitions: [cyl2, cyl3, cyl4]}
solver:
  method: rk4
  step_s: 50.0e-6
trace:
  every_n_steps: 200   # 10 ms, the CAN frames' cycle
can:
  enabled: true
  interface: vcan0
  bindings: can/engine_bindings.yaml
logging:
  every_n_steps: 20    # 1 ms: 20 s of closed loop in ~50 MB of log
inputs:                            # until the ECU's first frames
  airpath.throttle_cmd: 12.0       # %
  airpath.wastegate_cmd: 1.0       # open
  airpath.cam_in_cmd: 3.5          # deg
  airpath.cam_ex_cmd: 1.7          # deg
  crankshaft.speed_setpoint: 2500  # rpm
  crankshaft.load_torque: 0.0      # N m (free mode only)
  cyl1.spark_adv: 25.0             # deg BTDC
  cyl2.spark_adv: 25.0
  cyl3.spark_adv: 25.0
  cyl4.spark_adv: 25.0
  cyl1.fuel_mass: 1.50e-5          # kg per cycle: lambda ~1
  cyl2.fuel_mass: 1.50e-5
  cyl3.fuel_mass: 1.50e-5
  cyl4.fuel_mass: 1.50e-5
