# Site, weather and Earth-orientation defaults for the bundled at-sea run
# (config/scenarios/at-sea.yaml: East China Sea, 2024-11-20). Position and weather arrive
# live on their topics; Earth orientation is on no topic, so this file must carry the values
# of the night: with config/site.yaml's (2013) the UT1 - UTC error of 0.14 s biased every
# head's attitude by 1-1.5" at sea.
site:
  latitude_deg: 28.0        # WGS84 geodetic, north positive
  longitude_deg: 125.0      # east positive
  height_m: 12.0            # above the WGS84 ellipsoid
weather:
  temperature_c: 16.0
  pressure_hpa: 1016.0      # 0 turns refraction off
  relative_humidity: 0.75   # 0..1
  max_age_s: 600            # older live values are stale: the service degrades
earth_orientation:
  dut1_s: 0.045             # UT1 - UTC
  xp_arcsec: 0.18           # polar motion
  yp_arcsec: 0.26
