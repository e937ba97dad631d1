# Intel RealSense D435: Ahn et al. 2019 (thesis eq 41 with THESIS-NOTES note 4).
# sigma_z [m] = c0_m + c1 * z + c2_per_m * z^2 + angular_coeff_per_m_sqrt * z^1.5 * theta / (pi/2 - theta)^2
# z in metres, theta (angle of incidence) in radians.
model: d435
c0_m: 0.001063
c1: 0.0007278              # dimensionless (m per m)
c2_per_m: 0.003949         # 1/m
angular_coeff_per_m_sqrt: 0.022   # 1/sqrt(m)
max_incidence_deg: 85      # measurements beyond are rejected (thesis 3.3.2)
# Working range (Intel RealSense D400 product family data sheet: minimum depth about
# 0.1 m at 640x480 [0.28 m at 1280x720], ideal range up to about 10 m): the fusion's depth cut unless
# a fusion config or --depth-range says otherwise.
min_depth_m: 0.1
max_depth_m: 10.0
