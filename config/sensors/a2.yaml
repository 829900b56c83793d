# Star sensor A2, mounted in the port radar base, pointing to port.
# Camera values: the source paper's Table 1.
sensor: A2
name: A2 port
camera:
  focal_length_mm: 94.948
  pixel_pitch_mm: 0.013
  principal_point: {col_px: 508.235, row_px: 460.915}   # (column, row), row 0 at the top
  width_px: 1024
  height_px: 1024
  bit_depth: 16
  distortion: {k1: 0.0, k2: 0.0, k3: 0.0, p1: 0.0, p2: 0.0}
design_installation: {azimuth_deg: 275.0, elevation_deg: 35.0, roll_deg: 0.0}
effective_wavelength_um: 0.65
refraction_model: erfa        # none | paper | erfa
magnitude_limit: 6.5           # faintest V used for identification
blend_separation_px: 2.0       # navigation stars with a neighbour closer than this are dropped
