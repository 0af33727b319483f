# The seed paper's two first-order lags 1/(1 + tau*s) in series
# (Ben Khaled et al., E-COSM 2012, section 4.2, figures 3-4).
lag1:
  tau_s: {value: 0.5, unit: s, source: "seed paper section 4.2 (tau = 0.5 s)"}
  y0:    {value: 0.0, unit: "1", source: "at rest before the input step"}
lag2:
  tau_s: {value: 0.5, unit: s, source: "seed paper section 4.2 (tau = 0.5 s)"}
  y0:    {value: 0.0, unit: "1", source: "at rest before the input step"}
