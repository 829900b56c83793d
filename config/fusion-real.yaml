# Fusion of the star-sensor heads into the ship attitude and the radar-mount attitudes
# (docs/fusion.md), for heads that move in their mounts as on the paper's real night
# (config/scenarios/paper-dock-real.yaml, at-sea-real.yaml): each head's mount motion, as the
# dock calibration characterises it, is given (docs/fusion.md, "Weighting"). Otherwise the same
# as fusion.yaml. Used by tools/results.sh for the paper-noise runs.
#
# The heads, 1 to 8: the first is the reference head, whose mid-exposure epochs are the fused
# epochs. `sensor` is the head's sensor file, relative to this file. A head that moves in its
# mount at sea (a few arcsec across, up to a minute of arc about the boresight on a real ship)
# is told so, as characterised in dock (docs/fusion.md, "Weighting"), e.g.
#   - {id: A1, sensor: sensors/a1.yaml, mount_motion: {sigma_roll_arcsec: 63, sigma_y_arcsec: 7.1, sigma_z_arcsec: 5.9}}
heads:
  - {id: A1, sensor: sensors/a1.yaml, mount_motion: {sigma_roll_arcsec: 63.0, sigma_y_arcsec: 7.1, sigma_z_arcsec: 5.9}}
  - {id: A2, sensor: sensors/a2.yaml, mount_motion: {sigma_roll_arcsec: 54.0, sigma_y_arcsec: 5.0, sigma_z_arcsec: 3.1}}
max_skew_s: 0.06             # a head further than this from the epoch is not used
min_stars_per_sensor: 4      # a head contributes only with at least this many stars
max_sensor_age_s: 0.5        # live: an older head is missing
consistency_chi2: 30         # a head disagreeing with the others beyond this (3 dof) is left out
motion:                      # how heads off the epoch are brought to it
  window_s: 0.5              # the single-head attitudes fitted, s before the epoch
  polynomial_degree: 3       # of the rotation vector over the window (docs/fusion.md)
  max_rate_age_s: 0.2        # an angular-rate input older than this is not used
alignment:                   # head-alignment (hull flexure) monitor
  window_s: 60               # s averaged
  alarm_arcsec: 10           # alarm when a pair has turned by more than this since calibration
  min_epochs: 10
radar_mounts:
  # Fixed orientation of each radar mount relative to the deck, same Euler structure as a
  # sensor installation (R_deck_from_mount = Ry(A) Rz(-E) Rx(-g)); sigma_arcsec is the
  # mount's own installation uncertainty per axis.
  - id: 1
    name: stern-radar
    installation: {azimuth_deg: 180.0, elevation_deg: 0.0, roll_deg: 0.0}
    sigma_arcsec: 0.0
  - id: 2
    name: port-radar
    installation: {azimuth_deg: 270.0, elevation_deg: 0.0, roll_deg: 0.0}
    sigma_arcsec: 0.0
