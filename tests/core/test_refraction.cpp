// Refraction models against the Hohenkerk-Sinclair raytrace (1013.25 hPa, dry air,
// 0.59 um) and against each other, each within its documented tolerance
// (docs/refraction.md).
#include <gtest/gtest.h>

#include <cmath>

#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/refraction.hpp"

namespace astrodeck {
namespace {

constexpr double kDeg = kDegToRad;

double RhoArcsec(RefractionModel model, double zenith_deg, double temperature_c,
                 double pressure_hpa = 1013.25, double humidity = 0.0, double wavelength_um = 0.59) {
  const Refraction refraction({model, pressure_hpa, temperature_c, humidity, wavelength_um});
  return refraction.AtObservedElevation((90.0 - zenith_deg) * kDeg) * kRadToArcsec;
}

struct RaytraceRow {
  double zenith_deg, rho_0c_arcsec, rho_10c_arcsec;
};
const RaytraceRow kRaytrace[] = {
    {45, 60.17, 58.04}, {50, 71.68, 69.14}, {55, 85.84, 82.79}, {75, 221.48, 213.51}, {85, 614.2, 590.0}};

TEST(ErfaRefraction, MatchesRaytraceTo0Point06ArcsecBelowZ75) {
  for (const RaytraceRow& row : kRaytrace) {
    if (row.zenith_deg > 55) continue;
    EXPECT_NEAR(RhoArcsec(RefractionModel::kErfa, row.zenith_deg, 0.0), row.rho_0c_arcsec, 0.06)
        << "Z " << row.zenith_deg;
    EXPECT_NEAR(RhoArcsec(RefractionModel::kErfa, row.zenith_deg, 10.0), row.rho_10c_arcsec, 0.06)
        << "Z " << row.zenith_deg;
  }
}

TEST(ErfaRefraction, WithinHalfAnArcsecAtZ75) {
  EXPECT_NEAR(RhoArcsec(RefractionModel::kErfa, 75, 0.0), 221.48, 0.5);
  EXPECT_NEAR(RhoArcsec(RefractionModel::kErfa, 75, 10.0), 213.51, 0.5);
}

TEST(PaperRefraction, CaaModelWithinItsToleranceOfTheRaytrace) {
  // CAA as printed: 0.4" to Z = 55 deg, 1" at Z = 75 deg (docs/refraction.md has the table).
  for (const RaytraceRow& row : kRaytrace) {
    if (row.zenith_deg > 75) continue;
    const double tolerance = row.zenith_deg <= 55 ? 0.4 : 1.0;
    EXPECT_NEAR(RhoArcsec(RefractionModel::kPaper, row.zenith_deg, 0.0), row.rho_0c_arcsec, tolerance)
        << "Z " << row.zenith_deg;
    EXPECT_NEAR(RhoArcsec(RefractionModel::kPaper, row.zenith_deg, 10.0), row.rho_10c_arcsec, tolerance)
        << "Z " << row.zenith_deg;
  }
  // Paper notes: the CAA model as read gives 60.04" at Z = 45, 0 C.
  EXPECT_NEAR(RhoArcsec(RefractionModel::kPaper, 45, 0.0), 60.04, 0.01);
}

TEST(PaperRefraction, PulkovoCoefficientReadingIsSettledByTheRaytrace) {
  // With c7 = 2.87e-7": 614.6" at Z = 85, 0 C. The raytrace gives 614.2" (3" at 10 C).
  EXPECT_NEAR(RhoArcsec(RefractionModel::kPaper, 85, 0.0), 614.6, 0.1);
  EXPECT_NEAR(RhoArcsec(RefractionModel::kPaper, 85, 0.0), 614.2, 0.5);
  EXPECT_NEAR(RhoArcsec(RefractionModel::kPaper, 85, 10.0), 590.0, 3.0);
  // The other readings of the OCR's "2.87"" are far off: each power of ten moves the
  // Z = 85 value by tens of arcsec, so only 2.87e-7 fits.
  const double t = std::tan(85 * kDeg);
  const double c7_term_per_unit = std::pow(t, 7);
  const double base = PaperPulkovoRefractionArcsec(5 * kDeg, 0.0, 1013.25) + 2.87e-7 * c7_term_per_unit;
  EXPECT_GT(std::abs(base - 2.87e-6 * c7_term_per_unit - 614.2), 50.0);
  EXPECT_GT(std::abs(base - 2.87e-8 * c7_term_per_unit - 614.2), 5.0);
}

TEST(PaperRefraction, SwitchesFromPulkovoToCaaAt14Degrees) {
  const Refraction paper({RefractionModel::kPaper, 1021.7, 11.1, 0.5, 0.65});
  const double just_below = paper.AtObservedElevation(13.999 * kDeg) * kRadToArcsec;
  const double just_above = paper.AtObservedElevation(14.001 * kDeg) * kRadToArcsec;
  EXPECT_NEAR(just_below, PaperPulkovoRefractionArcsec(13.999 * kDeg, 11.1, 1021.7), 1e-9);
  EXPECT_NEAR(just_above, PaperCaaRefractionArcsec(14.001 * kDeg, 11.1, 1021.7), 1e-9);
  // The two models nearly agree at the switch (no jump of more than ~1").
  EXPECT_NEAR(just_below, just_above, 1.5);
}

TEST(RefractionModels, AgreeWithEachOtherOverTheWorkingRange) {
  // The paper's dock weather; 15 to 85 deg elevation. They share no code, only physics.
  for (double elevation_deg = 15; elevation_deg <= 85; elevation_deg += 5) {
    const double z = 90 - elevation_deg;
    const double erfa = RhoArcsec(RefractionModel::kErfa, z, 11.1, 1021.7, 0.0, 0.59);
    const double paper = RhoArcsec(RefractionModel::kPaper, z, 11.1, 1021.7);
    EXPECT_NEAR(paper, erfa, 0.01 * erfa + 0.3) << "E " << elevation_deg;
  }
}

TEST(ErfaRefraction, DependsOnWavelength) {
  // 0.55 -> 0.70 um drops refraction by ~0.43" at Z = 45 (paper notes).
  const double blue = RhoArcsec(RefractionModel::kErfa, 45, 0.0, 1013.25, 0.0, 0.55);
  const double red = RhoArcsec(RefractionModel::kErfa, 45, 0.0, 1013.25, 0.0, 0.70);
  EXPECT_NEAR(blue - red, 0.43, 0.05);
}

TEST(Refraction, TrueToObservedAndBackAgreeTo1Milliarcsec) {
  for (RefractionModel model : {RefractionModel::kErfa, RefractionModel::kPaper}) {
    const Refraction refraction({model, 1021.7, 11.1, 0.6, 0.65});
    for (double elevation_deg = 5.5; elevation_deg < 90; elevation_deg += 0.7) {
      const RefractionResult up = refraction.TrueToObserved(elevation_deg * kDeg);
      ASSERT_EQ(up.status, RefractionStatus::kOk);
      EXPECT_GE(up.refraction_rad, 0.0);
      const RefractionResult down = refraction.ObservedToTrue(up.observed_elevation_rad);
      EXPECT_NEAR(down.true_elevation_rad * kRadToArcsec, elevation_deg * 3600.0, 0.001);
      EXPECT_NEAR(down.refraction_rad, up.refraction_rad, 0.001 * kArcsecToRad);
    }
  }
}

TEST(Refraction, StarsBelow5DegreesAreRejectedWithAReason) {
  const Refraction refraction({RefractionModel::kErfa, 1013.25, 10.0, 0.5, 0.65});
  const RefractionResult low = refraction.ObservedToTrue(4.9 * kDeg);
  EXPECT_EQ(low.status, RefractionStatus::kBelowMinimumElevation);
  EXPECT_STREQ(RefractionStatusReason(low.status), "below_5deg_elevation");
  // A star 4.0 deg up (true) is lifted to ~4.2 deg: still rejected.
  EXPECT_EQ(refraction.TrueToObserved(4.0 * kDeg).status, RefractionStatus::kBelowMinimumElevation);
}

TEST(Refraction, ZeroPressureOrModelNoneTurnsItOff) {
  EXPECT_EQ(Refraction({RefractionModel::kErfa, 0.0, 10.0, 0.5, 0.65}).AtObservedElevation(0.5), 0.0);
  EXPECT_EQ(Refraction({RefractionModel::kPaper, 0.0, 10.0, 0.5, 0.65}).AtObservedElevation(0.5), 0.0);
  EXPECT_EQ(Refraction({RefractionModel::kNone, 1013.0, 10.0, 0.5, 0.65}).AtObservedElevation(0.5), 0.0);
}

TEST(Refraction, ChangesByTensOfArcsecAcrossAnEightDegreeField) {
  // Why one boresight correction is wrong: 36 vs 44 deg elevation.
  const Refraction refraction({RefractionModel::kErfa, 1021.7, 11.1, 0.5, 0.65});
  const double low = refraction.AtObservedElevation(36 * kDeg) * kRadToArcsec;
  const double high = refraction.AtObservedElevation(44 * kDeg) * kRadToArcsec;
  EXPECT_GT(low - high, 15.0);
}

}  // namespace
}  // namespace astrodeck
