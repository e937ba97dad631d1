# One standard deviation everywhere.
model: constant
sigma_m: 0.001
max_incidence_deg: 85   # measurements beyond are rejected (thesis 3.3.2)
# no depth range: the fusion defaults (FusionParams: 0.05-3.0 m) apply
