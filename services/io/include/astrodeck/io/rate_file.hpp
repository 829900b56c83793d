// rates.csv: an angular-rate input (gyro, INS) for `astrodeck fuse`, written by the simulator
// for scenarios with a gyro (docs/frame-folder.md).
//
//   utc,omega_x_deg_s,omega_y_deg_s,omega_z_deg_s,sigma_deg_s
//   2024-11-20T14:00:00.000Z,0.0123,-0.0004,0.2512,0.00028
//
// omega is the deck's body rate in deck axes (X bow, Y up, Z starboard), deg/s, defined by
// dR_dp_from_deck/dt = R_dp_from_deck [omega]x; sigma its 1 sigma per axis. Rows in time order.
#pragma once

#include <string>
#include <vector>

#include "astrodeck/core/angular_motion.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

Loaded<std::vector<AngularRateSample>> ReadRateFile(const std::string& path);
// Atomic; `samples` in time order.
bool WriteRateFile(const std::string& path, const std::vector<AngularRateSample>& samples, std::string* error);

}  // namespace astrodeck::io
