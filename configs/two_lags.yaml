# The default run: the seed paper's two first-order lags, one partition
# each, relaxed coupling, paced in real time at a 1 ms communication step.
run:
  duration_s: 3.0
  mode: realtime
model:
  name: two_lags
  parameters: params/two_lags.yaml
  layout: partitioned
executive:
  communication_step_s: 0.001
  coupling: relaxed
  core: 1
  priority: 80
solver:
  method: rk4
  step_s: 0.0005
inputs:
  lag1.u: 1.0    # unit step at t = 0
