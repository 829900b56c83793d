#include <gtest/gtest.h>

#include <cmath>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/service_config.hpp"

namespace astrodeck {
namespace {

bool HasIssue(const ConfigIssues& issues, const std::string& key) {
  for (const ConfigIssue& issue : issues) {
    if (issue.key == key) return true;
  }
  return false;
}

TEST(ConfigValidate, DefaultsAreValid) {
  EXPECT_TRUE(SensorConfig{}.Validate().empty());
  EXPECT_TRUE(SiteConfig{}.Validate().empty());
  EXPECT_TRUE(WeatherConfig{}.Validate().empty());
  EXPECT_TRUE(EarthOrientationConfig{}.Validate().empty());
  EXPECT_TRUE(FusionConfig{}.Validate().empty());
  EXPECT_TRUE(SensorServiceConfig{}.Validate().empty());
}

TEST(ConfigValidate, CandidateThresholdIsAnAngleFromZeroToTenDegrees) {
  SensorServiceConfig config;
  config.candidate_threshold_arcsec = 0.0;  // every re-calibration waits for the operator
  EXPECT_TRUE(config.Validate().empty());
  config.candidate_threshold_arcsec = -1.0;
  const ConfigIssues issues = config.Validate();
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "candidate_threshold_arcsec");
  EXPECT_EQ(issues[0].allowed, "[0, 36000] arcsec");
  config.candidate_threshold_arcsec = std::nan("");
  EXPECT_TRUE(HasIssue(config.Validate(), "candidate_threshold_arcsec"));
}

TEST(ConfigValidate, NegativeFocalLengthNamesKeyValueAndRange) {
  SensorConfig config;
  config.camera.focal_length_mm = -94.9;
  const ConfigIssues issues = config.Validate();
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "camera.focal_length_mm");
  EXPECT_EQ(issues[0].value, "-94.9");
  EXPECT_EQ(issues[0].allowed, "[1, 10000] mm");
}

TEST(ConfigValidate, NanIsRejected) {
  SiteConfig site;
  site.latitude_deg = std::nan("");
  EXPECT_TRUE(HasIssue(site.Validate(), "latitude_deg"));
}

TEST(ConfigValidate, PrincipalPointMustLieInTheImage) {
  CameraConfig camera;
  camera.principal_point_col_px = 1024.5;
  EXPECT_TRUE(HasIssue(camera.Validate(), "principal_point.col_px"));
}

TEST(ConfigValidate, InstallationAngleRanges) {
  InstallationAnglesDeg angles{360.0, 91.0, -180.0};
  const ConfigIssues issues = angles.Validate();
  EXPECT_TRUE(HasIssue(issues, "azimuth_deg"));
  EXPECT_TRUE(HasIssue(issues, "elevation_deg"));
  EXPECT_TRUE(HasIssue(issues, "roll_deg"));  // (-180, 180]: -180 is written as 180
}

TEST(ConfigValidate, FusionRejectsDuplicateHeadsAndMountIds) {
  FusionConfig fusion;
  fusion.heads = {{SensorId::kA1, "a1.yaml"}, {SensorId::kA1, "a1.yaml"}};
  fusion.radar_mounts = {RadarMountConfig{}, RadarMountConfig{}};
  const ConfigIssues issues = fusion.Validate();
  EXPECT_TRUE(HasIssue(issues, "heads[1].id"));
  EXPECT_TRUE(HasIssue(issues, "radar_mounts[1].id"));
}

TEST(ConfigValidate, FusionTakesOneToEightHeads) {
  FusionConfig fusion;
  fusion.heads.clear();
  EXPECT_TRUE(HasIssue(fusion.Validate(), "heads"));
  for (std::uint32_t i = 1; i <= 8; ++i) fusion.heads.push_back({static_cast<SensorId>(i), "s.yaml"});
  EXPECT_TRUE(fusion.Validate().empty());
  fusion.motion.polynomial_degree = 4;
  fusion.consistency_chi2 = 2.0;
  const ConfigIssues issues = fusion.Validate();
  EXPECT_TRUE(HasIssue(issues, "motion.polynomial_degree"));
  EXPECT_TRUE(HasIssue(issues, "consistency_chi2"));
}

TEST(SensorIdParse, AcceptsA1ToA8Only) {
  SensorId id{};
  EXPECT_TRUE(ParseSensorId("a2", &id));
  EXPECT_EQ(id, SensorId::kA2);
  EXPECT_TRUE(ParseSensorId("A8", &id));
  EXPECT_EQ(static_cast<int>(id), 8);
  EXPECT_STREQ(SensorIdName(id), "A8");
  EXPECT_FALSE(ParseSensorId("A9", &id));
  EXPECT_FALSE(ParseSensorId("A0", &id));
  EXPECT_FALSE(ParseSensorId("A10", &id));
  EXPECT_FALSE(ParseSensorId("", &id));
}

}  // namespace
}  // namespace astrodeck
