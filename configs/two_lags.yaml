# The default run: the seed paper's two first-order lags, one partition
# each on its own pinned worker, relaxed coupling, paced in real time at a
# 1 ms communication step.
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
  priority: 80
  overrun_policy: continue
  workers:
    - {cpu: 0, partitions: [lag1]}
    - {cpu: 1, partitions: [lag2]}
solver:
  method: rk4
  step_s: 0.0005
inputs:
  lag1.u: 1.0    # unit step at t = 0
