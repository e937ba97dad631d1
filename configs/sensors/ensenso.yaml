# Ensenso N35 (ROBI). A theoretical model, not a fit to Ensenso measurements (no published
# per-pixel fit is used here): the stereo error of thesis eq 37, sigma_z = z^2 sigma_d / (f b), with the
# ROBI camera file (f = 1083.097 px, b = 0.1011839 m) and sigma_d = 0.1 px, plus Ahn's
# angular form with the same proportion to the head-on sigma at 0.5 m as in Ahn's D435 model:
# 0.022 * sigma_ensenso(0.5 m, 0) / sigma_d435(0.5 m, 0) = 0.022 * 2.2813e-4 / 2.4142e-3.
# sigma_z [m] = c0_m + c2_per_m * z^2 + angular_coeff_per_m_sqrt * z^1.5 * theta / (pi/2 - theta)^2
model: ensenso
c0_m: 0.0
c2_per_m: 9.125e-4         # 1/m
angular_coeff_per_m_sqrt: 0.002079   # 1/sqrt(m)
max_incidence_deg: 85      # measurements beyond are rejected (thesis 3.3.2)
# Depth range: the one the ROBI fusion config used (Table 3 scenes lie well inside it), not a
# data-sheet value; the fusion's depth cut unless a fusion config or --depth-range says otherwise.
min_depth_m: 0.1
max_depth_m: 2.0
