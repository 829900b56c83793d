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
earth_orientation:
  dut1_s: 0.0               # UT1 - UTC (IERS Bulletin A)
  xp_arcsec: 0.0            # polar motion
  yp_arcsec: 0.0
