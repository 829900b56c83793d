# The source paper's dock night at the paper's noise level (its Table 2 per-frame scatter:
# A1 9.2" / 5.9" / 63.6", A2 6.1" / 3.1" / 54.6" in azimuth / elevation / roll): the same
# site, time, truth and sensors as paper-dock.yaml, with 3" seeing, 10 % scintillation and
# each head moving slowly in its mount (a Gauss-Markov rotation with a 2 s correlation time,
# docs/simulator.md). The true installation is the nominal one; the mount motion is zero
# mean, so a calibration can only average it down over the session's independent samples.
name: paper-dock-real
mode: dock
start_utc: 2013-03-15T13:00:00.000Z
frame_rate_hz: 10
track: {latitude_deg: 31.90, longitude_deg: 120.26, height_m: 5.0, course_deg: 0, speed_mps: 0}
attitude: {heading_deg: 46.474586111, pitch_deg: 0.0, roll_deg: 0.0}
weather: {temperature_c: 11.10, pressure_hpa: 1021.70, relative_humidity: 0.5}
# IERS Bulletin B values for 2013-03-15.
earth_orientation: {dut1_s: 0.18350, xp_arcsec: 0.04092, yp_arcsec: 0.35815}
# The simulator's truth refraction differs from the estimator's default (erfa) on purpose.
truth_refraction_model: paper
truth_wavelength_um: 0.65
exposure_s: 0.1
seeing_sigma_arcsec: 3.0
scintillation_sigma: 0.1
magnitude_limit: 7.5
imaging:
  psf_sigma_px: 0.8
  noise: true
false_objects: {satellite_streaks_per_frame: 0.02, cosmic_rays_per_frame: 0.2}
clouds: {dropout_probability: 0.0}
seed: 1  # the realized per-frame std of calibrate matches Table 2 within 30 % (docs/simulator.md)
sensors:
  - config: ../sensors/a1.yaml
    true_installation: {azimuth_deg: 185.1093, elevation_deg: 39.3734, roll_deg: -0.2262}
    frames: 160
    time_offset_s: 0.0
    mount_motion: {sigma_y_arcsec: 7.1, sigma_z_arcsec: 5.9, sigma_roll_arcsec: 63.0, correlation_time_s: 2.0}
  - config: ../sensors/a2.yaml
    true_installation: {azimuth_deg: 274.9246, elevation_deg: 35.1031, roll_deg: 0.0789}
    frames: 120
    time_offset_s: 0.0
    mount_motion: {sigma_y_arcsec: 5.0, sigma_z_arcsec: 3.1, sigma_roll_arcsec: 54.0, correlation_time_s: 2.0}
