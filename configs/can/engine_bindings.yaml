# Which engine port each signal of configs/engine.dbc carries (docs/can.md,
# "CAN frames"). Units convert on the way (model Pa -> DBC kPa, kg -> mg,
# ...). Outputs are named as in outputs.csv without the partition
# ("sensors.map"); "airpath/sensors.map" pins the partition.
dbc: ../engine.dbc

transmit:                       # engine -> ECU, each on its GenMsgCycleTime
  ENG_Speed:
    EngineSpeed: sensors.engine_speed
    CrankAngle: sensors.crank_angle
  ENG_Torque:
    TorqueBrake: sensors.torque_brake_avg
    TorqueIndicated: sensors.torque_ind_avg
    TorqueBrakeInst: sensors.torque_brake
  ENG_Intake:
    MAP: sensors.map
    BoostPressure: sensors.boost
    MAF: sensors.maf
  ENG_Lambda:
    Lambda: sensors.lambda
    AFR: sensors.afr
    TurboSpeed: sensors.turbo_speed
  ENG_Exhaust:
    ExhaustPressure: sensors.p_em
    ExhaustTemp: sensors.T_em
    IntakeAirTemp: sensors.T_im
  ENG_Actuators:
    ThrottlePos: sensors.throttle
    WastegatePos: sensors.wastegate
    CamIntakePos: sensors.cam_in
    CamExhaustPos: sensors.cam_ex
  ENG_Status:
    SimTime: bridge.sim_time
    OverrunCount: bridge.overruns
    FailsafeActive: bridge.failsafe_active
    FaultActive: bridge.fault_active
  HIL_Tick:                     # always last in its tick: lock-step controllers answer it
    SimTime: bridge.sim_time

# ECU -> engine: sample-and-hold inputs. Until the first frame the run
# config's `inputs:` hold; a frame silent for timeout_ms of simulated time
# (default 5 cycles) or malformed puts its signals to `failsafe` (in the
# DBC's unit, or `hold`: keep the last value) until the next valid frame.
receive:
  ECU_Airpath:
    timeout_ms: 50
    signals:
      ThrottleCmd: {input: airpath.throttle_cmd, failsafe: 0.0}       # closed
      WastegateCmd: {input: airpath.wastegate_cmd, failsafe: 100.0}   # open: no boost
      CamIntakeCmd: {input: airpath.cam_in_cmd, failsafe: 0.0}        # parked
      CamExhaustCmd: {input: airpath.cam_ex_cmd, failsafe: 0.0}
  ECU_Ignition:
    timeout_ms: 50
    signals:
      SparkAdvCyl1: {input: cyl1.spark_adv, failsafe: 0.0}  # retarded to TDC: low torque, no knock
      SparkAdvCyl2: {input: cyl2.spark_adv, failsafe: 0.0}
      SparkAdvCyl3: {input: cyl3.spark_adv, failsafe: 0.0}
      SparkAdvCyl4: {input: cyl4.spark_adv, failsafe: 0.0}
  ECU_Fuel:
    timeout_ms: 50
    signals:
      FuelMassCyl1: {input: cyl1.fuel_mass, failsafe: 0.0}  # fuel cut
      FuelMassCyl2: {input: cyl2.fuel_mass, failsafe: 0.0}
      FuelMassCyl3: {input: cyl3.fuel_mass, failsafe: 0.0}
      FuelMassCyl4: {input: cyl4.fuel_mass, failsafe: 0.0}
  BENCH_Dyno:                    # the test bench's dynamometer
    signals:
      SpeedSetpoint: {input: crankshaft.speed_setpoint, failsafe: hold}
      LoadTorque: {input: crankshaft.load_torque, failsafe: hold}
