# 2.0 L turbocharged 4-cylinder PFI SI engine (Renault F4Rt class), the
# model of docs/engine-model.md. Every value: unit and source. "calibrated"
# means tuned inside the source's range so that the reference table of
# engine-model.md holds (see tests/models/engine_test.cpp).
gas:
  R_J_kgK:      {value: 287.0, unit: J/(kg K), source: "engine-model.md Gas"}
  gamma_fresh:  {value: 1.35, unit: "1", source: "air + fuel vapour at 300-700 K, Heywood sec. 4.7 (engine-model.md gives ~1.38 for air)"}
  gamma_burned: {value: 1.30, unit: "1", source: "engine-model.md Gas"}
fuel:
  lhv_J_kg:   {value: 43.0e6, unit: J/kg, source: "engine-model.md Gas (gasoline)"}
  afr_stoich: {value: 14.6, unit: "1", source: "engine-model.md Gas (gasoline)"}
ambient:
  p_Pa: {value: 101325.0, unit: Pa, source: "ISA sea level"}
  T_K:  {value: 298.0, unit: K, source: "test-cell air, 25 C"}
geometry:
  bore_m:            {value: 0.0827, unit: m, source: "F4Rt, engine-model.md Kinematics"}
  stroke_m:          {value: 0.0930, unit: m, source: "F4Rt, engine-model.md Kinematics"}
  rod_m:             {value: 0.144, unit: m, source: "engine-model.md Kinematics"}
  compression_ratio: {value: 9.5, unit: "1", source: "engine-model.md Kinematics"}
  p_crankcase_Pa:    {value: 101325.0, unit: Pa, source: "vented crankcase at ambient"}
firing:  # where each cylinder's firing TDC lies on the 720 CAD crank cycle, order 1-3-4-2
  cyl1_deg: {value: 0.0, unit: deg, source: "firing order 1-3-4-2, engine-model.md Partitioning"}
  cyl3_deg: {value: 180.0, unit: deg, source: "firing order 1-3-4-2"}
  cyl4_deg: {value: 360.0, unit: deg, source: "firing order 1-3-4-2"}
  cyl2_deg: {value: 540.0, unit: deg, source: "firing order 1-3-4-2"}
valves:  # angles on the cylinder's own cycle, 0 = firing TDC, 360 = gas-exchange TDC
  intake:
    count:      {value: 2, unit: "1", source: "engine-model.md Cylinder (2 intake valves)"}
    diameter_m: {value: 0.031, unit: m, source: "engine-model.md Cylinder"}
    lift_max_m: {value: 0.009, unit: m, source: "engine-model.md Cylinder"}
    open_deg:   {value: 350.0, unit: deg, source: "IVO 10 BTDC, engine-model.md base timing"}
    close_deg:  {value: 590.0, unit: deg, source: "IVC 50 ABDC, engine-model.md base timing"}
  exhaust:
    count:      {value: 2, unit: "1", source: "engine-model.md Cylinder (2 exhaust valves)"}
    diameter_m: {value: 0.027, unit: m, source: "engine-model.md Cylinder"}
    lift_max_m: {value: 0.009, unit: m, source: "engine-model.md Cylinder"}
    open_deg:   {value: 130.0, unit: deg, source: "EVO 50 BBDC, engine-model.md base timing"}
    close_deg:  {value: 370.0, unit: deg, source: "EVC 10 ATDC, engine-model.md base timing"}
  cd_zero_lift:          {value: 0.70, unit: "1", source: "Cd 0.5-0.7 falling with L/D, engine-model.md"}
  cd_slope_per_l_over_d: {value: -0.70, unit: "1", source: "Cd 0.5 at L/D 0.29, engine-model.md"}
  psi_linear_above:      {value: 0.98, unit: "1", source: "engine-model.md: linearise Psi above ~0.97-0.99"}
combustion:
  wiebe_a:                   {value: 5.0, unit: "1", source: "engine-model.md Combustion"}
  wiebe_m:                   {value: 2.0, unit: "1", source: "engine-model.md (exponent m+1 = 3)"}
  burn_duration_deg:         {value: 50.0, unit: deg, source: "engine-model.md (40-60 CAD)"}
  ignition_delay_deg:        {value: 7.0, unit: deg, source: "engine-model.md (5-10 CAD)"}
  efficiency:                {value: 0.96, unit: "1", source: "combustion efficiency 0.95-0.98 near stoichiometric, Heywood fig. 4-23 (calibrated)"}
  peak_pressure_sample_deg:  {value: 15.0, unit: deg, source: "peak pressure ~15 CAD ATDC at MBT, Heywood sec. 9.2.2"}
heat_transfer:
  woschni_c1_gas_exchange: {value: 6.18, unit: "1", source: "Woschni, Heywood eq. 12.19"}
  woschni_c1_closed:       {value: 2.28, unit: "1", source: "Woschni, Heywood eq. 12.19"}
  woschni_c2_m_sK:         {value: 3.24e-3, unit: m/(s K), source: "Woschni, Heywood eq. 12.19"}
  woschni_scale:           {value: 1.0, unit: "1", source: "Woschni as published"}
  T_head_K:   {value: 390.0, unit: K, source: "engine-model.md Wall heat transfer"}
  T_liner_K:  {value: 380.0, unit: K, source: "engine-model.md Wall heat transfer"}
  T_piston_K: {value: 460.0, unit: K, source: "engine-model.md Wall heat transfer"}
injection:
  injector_flow_kg_s: {value: 4.0e-3, unit: kg/s, source: "PFI injector ~240 g/min at 3-4 bar (Bosch EV14 class)"}
  soi_deg:            {value: 200.0, unit: deg, source: "closed-valve injection in the exhaust stroke, common PFI calibration"}
  film_fraction:      {value: 0.3, unit: "1", source: "x-tau model, X 0.2-0.4, engine-model.md"}
  film_tau_s:         {value: 0.2, unit: s, source: "x-tau model, tau 0.1-0.5 s, engine-model.md"}
  port_volume_m3:     {value: 1.0e-4, unit: m3, source: "intake runner and port, ~0.1 L per cylinder"}
cylinder_init:
  p_Pa:              {value: 101325.0, unit: Pa, source: "at rest, ambient"}
  T_K:               {value: 350.0, unit: K, source: "warm engine charge"}
  residual_fraction: {value: 0.05, unit: "1", source: "typical residual gas fraction, Heywood sec. 6.4"}
volumes:  # LiU VEP 2.0 L, engine-model.md Airpath
  air_filter_m3:       {value: 0.015, unit: m3, source: "LiU VEP"}
  compressor_out_m3:   {value: 0.006, unit: m3, source: "LiU VEP"}
  cooler_m3:           {value: 0.0047, unit: m3, source: "LiU VEP"}
  intake_manifold_m3:  {value: 0.0018, unit: m3, source: "LiU VEP"}
  exhaust_manifold_m3: {value: 0.00159, unit: m3, source: "LiU VEP"}
  turbine_out_m3:      {value: 0.020, unit: m3, source: "LiU VEP"}
restrictions:
  H_air_filter: {value: 1.60e8, unit: 1/m4, source: "LiU VEP, engine-model.md"}
  H_cooler:     {value: 3.47e8, unit: 1/m4, source: "LiU VEP, engine-model.md"}
  H_exhaust:    {value: 2.10e8, unit: 1/m4, source: "LiU VEP, engine-model.md"}
  dp_linear_Pa: {value: 100.0, unit: Pa, source: "linear below a small dp, engine-model.md"}
throttle:
  a0_m2:       {value: 5.19e-6, unit: m2, source: "LiU VEP throttle area fit"}
  a1_m2:       {value: -6.39e-5, unit: m2, source: "LiU VEP throttle area fit"}
  a2_m2:       {value: 1.23e-3, unit: m2, source: "LiU VEP throttle area fit"}
  deg_per_pct: {value: 0.86, unit: deg, source: "LiU VEP: alpha = 0.86 pos + 4"}
  closed_deg:  {value: 4.0, unit: deg, source: "LiU VEP: alpha = 0.86 pos + 4"}
  gamma:       {value: 2.0, unit: "1", source: "empirical gamma of the LiU VEP fit"}
  tau_s:       {value: 0.1, unit: s, source: "engine-model.md throttle actuator"}
compressor:
  diameter_m:       {value: 0.040, unit: m, source: "turbine wheel of this frame size (assumed)"}
  K1:                 {value: 0.320, unit: "1", source: "LiU VEP"}
  K2:                 {value: 18.15, unit: "1", source: "LiU VEP"}
  eta_max:            {value: 0.736, unit: "1", source: "LiU VEP"}
  mdot_corr_opt_kg_s: {value: 0.135, unit: kg/s, source: "LiU VEP efficiency ellipse"}
  pi_opt_term:        {value: 2.10, unit: "1", source: "LiU VEP efficiency ellipse"}
  Q11:                {value: 35.0, unit: "1", source: "LiU VEP"}
  Q12:                {value: -3.31, unit: "1", source: "LiU VEP"}
  Q22:                {value: 0.730, unit: "1", source: "LiU VEP"}
  eta_min:            {value: 0.3, unit: "1", source: "engine-model.md (clipped at 0.3)"}
  gamma:              {value: 1.4, unit: "1", source: "air"}
  T_ref_K:            {value: 298.0, unit: K, source: "map reference temperature"}
  p_ref_Pa:           {value: 101300.0, unit: Pa, source: "map reference pressure"}
  H_windmill:         {value: 2.0e8, unit: 1/m4, source: "idle wheel as a restriction, about the air filter's (assumed)"}
cooler:
  effectiveness: {value: 0.8, unit: "1", source: "engine-model.md"}
  T_coolant_K:   {value: 300.0, unit: K, source: "air-to-air cooler, ambient side"}
turbine:
  k1:               {value: 0.020, unit: kg K^0.5/(s kPa), source: "calibrated: the LiU VEP fit (0.0292) is a larger turbine that cannot give 1.8 bar boost on this engine at 3000 rpm"}
  k2:               {value: 1.93, unit: "1", source: "LiU VEP"}
  eta_max:          {value: 0.637, unit: "1", source: "LiU VEP"}
  bsr_opt:          {value: 0.41, unit: "1", source: "LiU VEP"}
  diameter_m:       {value: 0.040, unit: m, source: "turbine wheel of this frame size (assumed)"}
  pi_linear_above:  {value: 0.98, unit: "1", source: "finite slope at Pi_t -> 1, as for Psi"}
wastegate:
  A_max_m2: {value: 4.9e-4, unit: m2, source: "engine-model.md"}
  cd:       {value: 0.9, unit: "1", source: "poppet wastegate (assumed)"}
  tau_s:    {value: 0.1, unit: s, source: "engine-model.md"}
turbo:
  inertia_kgm2:    {value: 5.0e-5, unit: kg m2, source: "engine-model.md (2.5e-5 - 1.25e-4)"}
  friction_Nms:    {value: 9.7e-7, unit: N m s, source: "engine-model.md"}
  omega_min_rad_s: {value: 500.0, unit: rad/s, source: "floor that keeps 1/omega finite at standstill"}
  omega0_rad_s:    {value: 8000.0, unit: rad/s, source: "start near the part-load speed (76 krpm)"}
cams:
  intake_max_advance_deg: {value: 40.0, unit: deg, source: "engine-model.md phaser range"}
  exhaust_max_retard_deg: {value: 30.0, unit: deg, source: "engine-model.md phaser range"}
  tau_s:                  {value: 0.1, unit: s, source: "hydraulic phaser, first-order (assumed)"}
airpath_init:
  T_exhaust_K: {value: 900.0, unit: K, source: "warm exhaust at start"}
crankshaft:
  free_running: {value: 0, unit: "1", source: "0: dynamometer holds the speed (seed paper's runs); 1: free"}
  inertia_kgm2: {value: 0.2, unit: kg m2, source: "engine-model.md"}
  dyno_tau_s:   {value: 0.05, unit: s, source: "dynamometer speed loop (assumed)"}
  speed0_rpm:   {value: 2500.0, unit: rpm, source: "seed paper's operating point"}
  theta0_deg:   {value: 0.0, unit: deg, source: "start at cylinder 1 firing TDC"}
friction:  # Chen-Flynn, engine-model.md
  A_Pa:       {value: 0.4e5, unit: Pa, source: "engine-model.md (0.4 bar)"}
  B:          {value: 0.005, unit: "1", source: "engine-model.md"}
  C_Pa_s_m:   {value: 0.08e5, unit: Pa s/m, source: "engine-model.md (0.08 bar s/m)"}
  D_Pa_s2_m2: {value: 100.0, unit: Pa s2/m2, source: "engine-model.md (1e-3 bar s2/m2)"}
sensors:
  lambda_transport_delay_s: {value: 0.04, unit: s, source: "about one cycle at 3000 rpm, engine-model.md"}
  lambda_tau_s:             {value: 0.07, unit: s, source: "wide-band sensor, engine-model.md (50-100 ms)"}
  T_exhaust_tau_s:          {value: 0.5, unit: s, source: "sheathed thermocouple (assumed)"}
