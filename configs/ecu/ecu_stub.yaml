# Calibration of the emulated ECU (ecu_stub) for the hilsim 2.0 L turbo
# engine. Maps are piecewise linear, clamped at their ends. Engine facts
# repeat configs/params/engine.yaml (the ECU knows the engine only as its
# calibrator does); gains were tuned on closed-loop runs (docs/closed-loop.md).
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
  offset_deg: 0.0             # added to the whole map (a global trim; campaigns sweep it)

cams:                         # MAP -> cam phaser setpoints, deg
  map_kPa: [20, 50, 100, 200]
  intake_deg: [0, 4, 6, 0]
  exhaust_deg: [0, 2, 2, 0]

safe_state:                   # watchdog: what the ECU commands without engine data
  throttle_pct: 0.0
  wastegate_pct: 100.0
  spark_deg: 0.0
  fuel_mg: 0.0

diagnostics:                  # plausibility checks: each sets its DTC (latched for the run) once its
                              # condition has held for its debounce; ECU_Diag carries them (docs/diagnostics.md)
  lambda_implausible:         # fallback: open-loop fuel
    band: [0.6, 1.6]          # the closed loop runs 0.91-1.05 (the default scenario's run, docs/diagnostics.md); a mixture
                              # outside this misfires or the sensor is broken
    debounce_s: 0.5           # ~5x the sensor's delay plus lag (0.04 + 0.07 s, engine.yaml sensors)
  lambda_stuck:               # the trim at +-lambda.trim_limit; fallback: open-loop fuel
    debounce_s: 0.3           # nominally |trim| <= 5.3 %; 3x the sensor's delay plus lag, so a real excursion
                              # shows in the sensor and brings the trim back first
  map_out_of_range:           # fallback: MAP from the speed-density model for the spark and cam maps
    range_kPa: [10, 300]      # the engine runs 44-165 kPa; below 10 or above 300 is a broken sensor or wire
    debounce_s: 0.1           # 10 tasks: past a single bad sample, before wrong maps matter
  map_implausible:            # |MAP - model| > max_deviation x model; same fallback
    max_deviation: 0.35       # the model is within 30 % of MAP over the tip-in (one sample at 29 %)
    debounce_s: 0.5           # the model is more than 20 % off for at most 30 ms (the tip-in), a drift stays
  map_model:                  # MAP = m_air n_cyl R T / (eta_v V_d), m_air the ECU's air per cylinder and cycle
    displacement_L: 1.998     # 4 x pi/4 x (82.7 mm)^2 x 93.0 mm, engine.yaml geometry bore_m, stroke_m
    volumetric_efficiency: 0.88  # median of the ECU's air estimate against MAP over the default scenario's
                              # run (part load 0.86, full load 0.90)
  engine_frame_lost:          # an engine frame the ECU reads missing; fallback: none (the watchdog's safe state)
    cycles: 3                 # 30 ms of a 10 ms frame: named well before the 100 ms watchdog
  engine_frame_corrupt:       # bad checksum, wrong length, counter not +1; fallback: none (bad frames are not used)
    errors: 2                 # one bad frame can be a lost one (a counter jump); two in a second are a fault
    window_s: 1.0
  misfire:                    # a cylinder's mean instantaneous torque in its expansion strokes far below the
                              # others'; fallback: fuel cut on that cylinder
    firing_tdc_deg: [0, 540, 180, 360]  # cylinders 1..4 on CrankAngle, engine.yaml firing (order 1-3-4-2)
    window_s: 1.0             # 100 samples, 25 per cylinder at 2500 rpm (an alias period is 24, docs/diagnostics.md)
    phase_bins: 6             # 30 deg bins across the stroke: the 6 angles each cylinder is sampled at at 2500 rpm
    min_phase_bins: 2         # fewer shared by all cylinders (2000, 2400: each sampled at other angles;
                              # 3000 rpm: all at dead centres): no judgement (docs/diagnostics.md)
    max_deficit: 0.8          # a misfire takes the cylinder's indicated torque out of its strokes: 1.4x the
                              # others' mean at part load (-20 against 46 N m), 1.1x at full load; an injector
                              # at half flow, the trim making up the rest, ~0.7x (weak, not missing); nominally
                              # within 1.5 % steady, 28 % in the tip-in's torque step (the default scenario's run)
    min_torque_Nm: 20         # below, near zero load, the deficit is in the compression and friction noise
    debounce_s: 0.2           # on top of the window's own averaging
  boost_deviation:            # boost control on (target > 0), |boost - target| too large; fallback: boost
                              # limp-home (wastegate open, no target)
    max_deviation_kPa: 25
    debounce_s: 3.0           # the tip-in scenario allows 2.5 s to reach 144 of 160 kPa (the turbo's inertia,
                              # 1.8 s more than 25 kPa below in its run): a plant that meets it never sets it
    overboost_kPa: 15         # above the target: a wastegate stuck shut; the closed loop overshoots < 5 kPa
    overboost_debounce_s: 0.3 # over-boost stresses the turbocharger and the engine: named fast
