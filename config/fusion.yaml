# Fusion of the two star sensors into the ship attitude and the radar-mount attitudes.
sensors: [A1, A2]
max_time_offset_s: 0.05      # attitudes further apart in time are not fused together
min_stars_per_sensor: 4      # a sensor contributes only with at least this many stars
max_sensor_age_s: 0.5        # older sensor attitudes are dropped
output_rate_hz: 10
radar_mounts:
  # Fixed orientation of each radar mount relative to the deck, same Euler structure as a
  # sensor installation (R_deck_from_mount = Ry(A) Rz(-E) Rx(-g)).
  - id: 1
    name: stern-radar
    installation: {azimuth_deg: 0.0, elevation_deg: 0.0, roll_deg: 0.0}
  - id: 2
    name: port-radar
    installation: {azimuth_deg: 0.0, elevation_deg: 0.0, roll_deg: 0.0}
