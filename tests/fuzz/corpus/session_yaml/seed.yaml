sensor: A1
site: {latitude_deg: 31.9, longitude_deg: 120.26, height_m: 5.0}
weather: {temperature_c: 11.1, pressure_hpa: 1021.7, relative_humidity: 0.5}
earth_orientation: {dut1_s: 0.1835, xp_arcsec: 0.04092, yp_arcsec: 0.35815}
reference_attitude: {heading_deg: 46.474586111, pitch_deg: 0.0, roll_deg: 0.0, sigma_heading_arcsec: 1.5, sigma_level_arcsec: 1.0}
