# Star sensor A1, mounted in the stern radar base, pointing astern.
# Camera values: the source paper's Table 1. Pixel pitch: 8 deg over 1024 px at
# f = 94.938 mm gives 13.0 um (28.25"/px, FOV 8.02 deg); see docs/conventions.md.
sensor: A1
name: A1 stern
camera:
  focal_length_mm: 94.938
  pixel_pitch_mm: 0.013
  principal_point: {col_px: 512.556, row_px: 497.985}   # (column, row), row 0 at the top
  width_px: 1024
  height_px: 1024
  bit_depth: 16
  distortion: {k1: 0.0, k2: 0.0, k3: 0.0, p1: 0.0, p2: 0.0}
# Design installation, R_deck_from_sensor = Ry(A) Rz(-E) Rx(-g): azimuth from the bow toward
# starboard, elevation above the deck plane, roll about the boresight. Known to arcminutes
# only; dock calibration measures the true values.
design_installation: {azimuth_deg: 185.0, elevation_deg: 40.0, roll_deg: 0.0}
effective_wavelength_um: 0.65
refraction_model: erfa        # none | paper | erfa
magnitude_limit: 6.5           # faintest V used for identification
blend_separation_px: 2.0       # navigation stars with a neighbour closer than this are dropped
# Image processing, identification and attitude (docs/configuration.md lists every key;
# omitted keys take the defaults documented there).
pipeline:
  extraction:
    threshold_sigma: 5.0
    psf_sigma_px: 0.8
    saturation_adu: 60000       # the detector clips at full well, below the 16-bit top code
    learn_hot_pixels: true
  identification: {pair_tolerance_arcsec: 60, verify_gate_arcsec: 60, max_false_match_probability: 1.0e-3}
  tracking: {enabled: true, coarse_gate_px: 25, fine_gate_arcsec: 60, min_tracked_stars: 5, max_prior_age_s: 2.0}
  noise: {centroid_scale: 1.5, centroid_floor_px: 0.01, systematic_arcsec: 1.0}
# The per-sensor service astrodeck-sensor (docs/services.md).
service:
  calibration_file: state/calibration-a1.yaml   # loaded at start, written after a dock calibration
  start_mode: measure          # measure | calibrate (dock calibration from the start)
  calibration_frames: 0        # calibrate: solve after this many solved frames; 0 = on CALIBRATION_STOP
  max_position_age_s: 10       # older ship position: DEGRADED (weather: site.yaml weather.max_age_s)
  status_period_s: 1.0         # ServiceStatus heartbeat
  candidate_threshold_arcsec: 60  # a re-calibration moved further waits for the operator (calibration accept)
  calibration: {min_frames: 3, min_stars_per_frame: 5, max_frame_residual_arcsec: 10}
