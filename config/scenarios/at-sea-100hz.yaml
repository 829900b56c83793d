# at-sea.yaml at 100 Hz, for the frame-rate benchmark (astrodeck_bench_e2e_latency ... 100 Hz):
# the same night, ship and seaway, 8 ms exposures (a trail of up to ~3 px), the two sensors
# exposing 5 ms apart, 5 s of frames (played in a loop by `simulate --repeat`).
name: at-sea-100hz
mode: sea
start_utc: 2024-11-20T14:00:00.000Z
frame_rate_hz: 100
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
exposure_s: 0.008
seeing_sigma_arcsec: 1.0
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
    frames: 500
    time_offset_s: 0.0
  - config: ../sensors/a2.yaml
    true_installation: {azimuth_deg: 274.9246, elevation_deg: 35.1031, roll_deg: 0.0789}
    frames: 500
    time_offset_s: 0.005
