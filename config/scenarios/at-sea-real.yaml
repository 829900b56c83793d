# The at-sea night of at-sea.yaml at the paper's noise level: 3" seeing, 10 % scintillation
# and each head moving in its mount as in paper-dock-real.yaml (docs/simulator.md).
# At sea, East China Sea, a November night: 30 s at 10 Hz under way at 8 m/s with a
# realistic seaway (roll 5 deg / 11 s plus 1.2 deg / 6.1 s, pitch 1.5 deg / 7.3 s, yaw
# 0.4 deg / 15 s). The two sensors expose 50 ms apart. Short exposures limit motion blur:
# 2.9 deg/s peak roll rate smears a star by ~18 px in 50 ms.
name: at-sea-real
mode: sea
start_utc: 2024-11-20T14:00:00.000Z
frame_rate_hz: 10
track: {latitude_deg: 28.0, longitude_deg: 125.0, height_m: 12.0, course_deg: 120.0, speed_mps: 8.0}
attitude:
  heading_deg: 120.0
  pitch_deg: 0.2
  roll_deg: -0.3
  heading_terms:
    - {amplitude_deg: 0.4, period_s: 15.0, phase_deg: 30.0}
  pitch_terms:
    - {amplitude_deg: 1.5, period_s: 7.3, phase_deg: 0.0}
  roll_terms:
    - {amplitude_deg: 5.0, period_s: 11.0, phase_deg: 90.0}
    - {amplitude_deg: 1.2, period_s: 6.1, phase_deg: 10.0}
weather: {temperature_c: 16.0, pressure_hpa: 1016.0, relative_humidity: 0.75}
earth_orientation: {dut1_s: 0.045, xp_arcsec: 0.18, yp_arcsec: 0.26}
truth_refraction_model: paper
truth_wavelength_um: 0.65
exposure_s: 0.05
seeing_sigma_arcsec: 3.0
scintillation_sigma: 0.1
magnitude_limit: 7.5
imaging:
  psf_sigma_px: 0.8
  sky_background_e_per_px_per_s: 300
  noise: true
false_objects: {satellite_streaks_per_frame: 0.05, cosmic_rays_per_frame: 0.5}
clouds: {dropout_probability: 0.03, max_clouded_transparency: 0.2}
# The ship's INS: its deck angular rate at 100 Hz, 1.2"/s noise per sample (a ring-laser
# grade 0.002 deg/sqrt(h)); `astrodeck fuse --rates` aligns the heads' exposures with it.
gyro: {rate_hz: 100, noise_arcsec_per_s: 1.2}
seed: 20241120
sensors:
  - config: ../sensors/a1.yaml
    true_installation: {azimuth_deg: 185.1093, elevation_deg: 39.3734, roll_deg: -0.2262}
    frames: 300
    time_offset_s: 0.0
    mount_motion: {sigma_y_arcsec: 7.1, sigma_z_arcsec: 5.9, sigma_roll_arcsec: 63.0, correlation_time_s: 2.0}
  - config: ../sensors/a2.yaml
    true_installation: {azimuth_deg: 274.9246, elevation_deg: 35.1031, roll_deg: 0.0789}
    frames: 300
    time_offset_s: 0.05
    mount_motion: {sigma_y_arcsec: 5.0, sigma_z_arcsec: 3.1, sigma_roll_arcsec: 54.0, correlation_time_s: 2.0}
