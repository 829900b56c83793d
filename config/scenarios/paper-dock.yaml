# The source paper's dock experiment: Jiangyin, night of 2013-03-15, ship on its blocks.
# Truth: heading 46 deg 28' 28.51" from the theodolite, deck level. The TRUE installation
# angles are the paper's calibrated means (Tables 2 and 3); the sensor files hold only the
# design angles (185/40/0, 275/35/0), as on a real ship.
name: paper-dock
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
seeing_sigma_arcsec: 1.0
magnitude_limit: 7.5
imaging:
  psf_sigma_px: 0.8
  noise: true
false_objects: {satellite_streaks_per_frame: 0.02, cosmic_rays_per_frame: 0.2}
clouds: {dropout_probability: 0.0}
seed: 20130315
sensors:
  - config: ../sensors/a1.yaml
    true_installation: {azimuth_deg: 185.1093, elevation_deg: 39.3734, roll_deg: -0.2262}
    frames: 160
    time_offset_s: 0.0
  - config: ../sensors/a2.yaml
    true_installation: {azimuth_deg: 274.9246, elevation_deg: 35.1031, roll_deg: 0.0789}
    frames: 120
    time_offset_s: 0.0
