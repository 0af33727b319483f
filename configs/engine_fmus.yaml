# The seed paper's workflow (section 5.1): the engine split into parts, each
# part exported as an FMI model-exchange FMU, the FMUs run partitioned under
# the executive. The build exports them (hilsim export-fmu --config
# configs/engine_2500rpm.yaml --partition '*' -o build/engine_fmus; target
# hilsim_engine_fmus); this run is engine_2500rpm.yaml from those FMUs and
# gives the built-in partitioned engine's results (tests/fmu_export).
# The airpath partition's FMU keeps its components' names inside
# (airpath.crankshaft.omega); a one-component part's FMU does not (cyl1.p_im).
run:
  duration_s: 0.6
  mode: afap
model:
  name: system
  components:
    - {name: airpath, fmu: ../build/engine_fmus/airpath.fmu}
    - {name: cyl1, fmu: ../build/engine_fmus/cyl1.fmu}
    - {name: cyl2, fmu: ../build/engine_fmus/cyl2.fmu}
    - {name: cyl3, fmu: ../build/engine_fmus/cyl3.fmu}
    - {name: cyl4, fmu: ../build/engine_fmus/cyl4.fmu}
  connections:
    # cylinder 1
    - [airpath.airpath.p_im, cyl1.p_im]
    - [airpath.airpath.T_im, cyl1.T_im]
    - [airpath.airpath.p_em, cyl1.p_em]
    - [airpath.airpath.T_em, cyl1.T_em]
    - [airpath.airpath.F_em, cyl1.F_em]
    - [airpath.airpath.cam_in, cyl1.cam_in]
    - [airpath.airpath.cam_ex, cyl1.cam_ex]
    - [airpath.crankshaft.omega, cyl1.omega]
    - [cyl1.mdot_iv, airpath.airpath.mdot_iv_1]
    - [cyl1.Hdot_iv, airpath.airpath.Hdot_iv_1]
    - [cyl1.mdot_ev, airpath.airpath.mdot_ev_1]
    - [cyl1.Hdot_ev, airpath.airpath.Hdot_ev_1]
    - [cyl1.Fdot_ev, airpath.airpath.Fdot_ev_1]
    - [cyl1.tau_ind, airpath.crankshaft.tau_ind_1]
    - [cyl1.tau_ind, airpath.sensors.tau_ind_1, sample]   # the torque sensor reads it as it is
    - [cyl1.p_peak, airpath.friction.p_peak_1]
    # cylinder 2
    - [airpath.airpath.p_im, cyl2.p_im]
    - [airpath.airpath.T_im, cyl2.T_im]
    - [airpath.airpath.p_em, cyl2.p_em]
    - [airpath.airpath.T_em, cyl2.T_em]
    - [airpath.airpath.F_em, cyl2.F_em]
    - [airpath.airpath.cam_in, cyl2.cam_in]
    - [airpath.airpath.cam_ex, cyl2.cam_ex]
    - [airpath.crankshaft.omega, cyl2.omega]
    - [cyl2.mdot_iv, airpath.airpath.mdot_iv_2]
    - [cyl2.Hdot_iv, airpath.airpath.Hdot_iv_2]
    - [cyl2.mdot_ev, airpath.airpath.mdot_ev_2]
    - [cyl2.Hdot_ev, airpath.airpath.Hdot_ev_2]
    - [cyl2.Fdot_ev, airpath.airpath.Fdot_ev_2]
    - [cyl2.tau_ind, airpath.crankshaft.tau_ind_2]
    - [cyl2.tau_ind, airpath.sensors.tau_ind_2, sample]   # the torque sensor reads it as it is
    - [cyl2.p_peak, airpath.friction.p_peak_2]
    # cylinder 3
    - [airpath.airpath.p_im, cyl3.p_im]
    - [airpath.airpath.T_im, cyl3.T_im]
    - [airpath.airpath.p_em, cyl3.p_em]
    - [airpath.airpath.T_em, cyl3.T_em]
    - [airpath.airpath.F_em, cyl3.F_em]
    - [airpath.airpath.cam_in, cyl3.cam_in]
    - [airpath.airpath.cam_ex, cyl3.cam_ex]
    - [airpath.crankshaft.omega, cyl3.omega]
    - [cyl3.mdot_iv, airpath.airpath.mdot_iv_3]
    - [cyl3.Hdot_iv, airpath.airpath.Hdot_iv_3]
    - [cyl3.mdot_ev, airpath.airpath.mdot_ev_3]
    - [cyl3.Hdot_ev, airpath.airpath.Hdot_ev_3]
    - [cyl3.Fdot_ev, airpath.airpath.Fdot_ev_3]
    - [cyl3.tau_ind, airpath.crankshaft.tau_ind_3]
    - [cyl3.tau_ind, airpath.sensors.tau_ind_3, sample]   # the torque sensor reads it as it is
    - [cyl3.p_peak, airpath.friction.p_peak_3]
    # cylinder 4
    - [airpath.airpath.p_im, cyl4.p_im]
    - [airpath.airpath.T_im, cyl4.T_im]
    - [airpath.airpath.p_em, cyl4.p_em]
    - [airpath.airpath.T_em, cyl4.T_em]
    - [airpath.airpath.F_em, cyl4.F_em]
    - [airpath.airpath.cam_in, cyl4.cam_in]
    - [airpath.airpath.cam_ex, cyl4.cam_ex]
    - [airpath.crankshaft.omega, cyl4.omega]
    - [cyl4.mdot_iv, airpath.airpath.mdot_iv_4]
    - [cyl4.Hdot_iv, airpath.airpath.Hdot_iv_4]
    - [cyl4.mdot_ev, airpath.airpath.mdot_ev_4]
    - [cyl4.Hdot_ev, airpath.airpath.Hdot_ev_4]
    - [cyl4.Fdot_ev, airpath.airpath.Fdot_ev_4]
    - [cyl4.tau_ind, airpath.crankshaft.tau_ind_4]
    - [cyl4.tau_ind, airpath.sensors.tau_ind_4, sample]   # the torque sensor reads it as it is
    - [cyl4.p_peak, airpath.friction.p_peak_4]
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
  every_n_steps: 2
logging:
  ring_capacity: 16384
inputs:
  airpath.airpath.throttle_cmd: 12.0       # %
  airpath.airpath.wastegate_cmd: 1.0
  airpath.airpath.cam_in_cmd: 0.0          # deg
  airpath.airpath.cam_ex_cmd: 0.0          # deg
  airpath.crankshaft.speed_setpoint: 2500  # rpm
  airpath.crankshaft.load_torque: 0.0      # N m
  cyl1.spark_adv: 25.0                     # deg BTDC
  cyl2.spark_adv: 25.0
  cyl3.spark_adv: 25.0
  cyl4.spark_adv: 25.0
  cyl1.fuel_mass: 1.54e-5                  # kg per cycle
  cyl2.fuel_mass: 1.54e-5
  cyl3.fuel_mass: 1.54e-5
  cyl4.fuel_mass: 1.54e-5
  # The plant's fault inputs at their healthy values: an FMU's input is given
  # here like any other (docs/faults.md; a fault list can drive them).
  airpath.airpath.boost_leak_area: 0.0     # m2
  cyl1.misfire: 0.0                        # share of the charge not burning
  cyl2.misfire: 0.0
  cyl3.misfire: 0.0
  cyl4.misfire: 0.0
  cyl1.injector_flow_fraction: 1.0         # of the injector's rated flow
  cyl2.injector_flow_fraction: 1.0
  cyl3.injector_flow_fraction: 1.0
  cyl4.injector_flow_fraction: 1.0
