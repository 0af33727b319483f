# Calibration of the emulated ECU (ecu_stub) for the hilsim 2.0 L turbo
# engine. Maps are piecewise linear, clamped at their ends. Engine facts
# repeat configs/params/engine.yaml (the ECU knows the engine only as its
# calibrator does); gains were tuned on closed-loop runs (README).
period_ms: 10                 # every control task
engine:
  cylinders: 4
  afr_stoich: 14.6            # configs/params/engine.yaml fuel.afr_stoich
  film_fraction: 0.3          # x-tau wall film, engine.yaml injection.film_fraction
  film_tau_s: 0.2             # engine.yaml injection.film_tau_s
  boost_volume_L: 10.7        # compressor outlet 6 L + charge-air cooler 4.7 L (engine-model.md, LiU VEP)
  R_air_J_kgK: 287.0
watchdog_ms: 100              # no engine frame this long (simulated time): safe state

throttle:                     # pedal -> throttle opening
  pedal_pct:    [0, 10, 20, 30, 50, 70, 100]
  throttle_pct: [0, 6, 12, 18, 35, 70, 100]

boost:                        # pedal -> boost pressure target (absolute), PI on the wastegate
  pedal_pct:        [0, 60, 80, 100]
  target_kPa:       [0, 0, 135, 160]   # 0: no boost control, wastegate open
  feedforward_pct:  [100, 100, 45, 25] # wastegate opening expected at the target
  kp_pct_per_kPa: 0.8
  ki_pct_per_kPa_s: 2.0

lambda:                       # feed-forward fuel from MAF, PI trim on measured lambda
  target: 1.0
  kp: 0.2
  ki_per_s: 4.0
  trim_limit: 0.25            # +-25 % of the feed-forward
  maf_filter_s: 0.02          # first-order filter on the MAF signal
  pressure_filter_s: 0.05     # on boost pressure and its rate (the filling correction)

spark:                        # MAP -> spark advance, deg before firing TDC
  map_kPa: [20, 50, 100, 150, 200]
  advance_deg: [30, 25, 21, 18, 16]

cams:                         # MAP -> cam phaser setpoints, deg
  map_kPa: [20, 50, 100, 200]
  intake_deg: [0, 4, 6, 0]
  exhaust_deg: [0, 2, 2, 0]

safe_state:                   # watchdog: what the ECU commands without engine data
  throttle_pct: 0.0
  wastegate_pct: 100.0
  spark_deg: 0.0
  fuel_mg: 0.0
