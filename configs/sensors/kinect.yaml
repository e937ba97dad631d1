# Kinect-type structured light / ToF: Nguyen, Izadi, Lovell 2012.
# sigma_z [m] = c0_m + c2_per_m * (z - z0_m)^2 + angular_coeff_m_sqrt / sqrt(z) * theta^2 / (pi/2 - theta)^2
model: kinect
c0_m: 0.0012
c2_per_m: 0.0019           # 1/m
z0_m: 0.4
angular_coeff_m_sqrt: 0.0001   # sqrt(m)
max_incidence_deg: 85      # measurements beyond are rejected (thesis 3.3.2)
# Working range of Kinect-type sensors (Kinect for Windows: 0.8-4.0 m default mode,
# 0.4-3.0 m near mode; Nguyen et al. fit 0.5-3 m): the union of the modes, as the fusion's
# depth cut unless a fusion config or --depth-range says otherwise.
min_depth_m: 0.4
max_depth_m: 4.0
