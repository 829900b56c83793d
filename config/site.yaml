# Site, weather and Earth-orientation defaults. Services use these until live values arrive
# on the ship-position and weather topics. Defaults: the paper's dock near Jiangyin on
# 2013-03-15.
site:
  latitude_deg: 31.90       # WGS84 geodetic, north positive
  longitude_deg: 120.26     # east positive
  height_m: 5.0             # above the WGS84 ellipsoid
weather:
  temperature_c: 11.10
  pressure_hpa: 1021.70     # 0 turns refraction off
  relative_humidity: 0.5    # 0..1
  max_age_s: 600            # older live values are stale: the service degrades
# Earth orientation: a UT1 - UTC error of 0.1 s turns every star by 1.5" about the Earth's
# axis. For long runs name an IERS finals2000A file (observed values and Bulletin A
# predictions, interpolated at each frame's time; read again when it is replaced):
#   earth_orientation_file:
#     path: /var/lib/astrodeck/finals2000A.all   # or relative to this file
#     warn_after_days: 30      # a prediction older than this (past the last observed day): warn
#     degrade_after_days: 90   # ... older than this: the attitude is DEGRADED
# The values below are then used only outside the file's days. Values: IERS Bulletin B for
# 2013-03-15 (docs/deployment.md#earth-orientation).
earth_orientation:
  dut1_s: 0.18350           # UT1 - UTC
  xp_arcsec: 0.04092        # polar motion
  yp_arcsec: 0.35815
