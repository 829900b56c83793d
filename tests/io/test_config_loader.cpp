// YAML loading: the bundled files load, and every kind of bad input names file, line,
// key, value and allowed range.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/io/config_loader.hpp"

namespace astrodeck::io {
namespace {

using ::testing::HasSubstr;

const ConfigError* FindError(const std::vector<ConfigError>& errors, const std::string& key) {
  for (const ConfigError& error : errors) {
    if (error.key == key) return &error;
  }
  return nullptr;
}

// A valid sensor file with one line replaced, for targeted bad-input tests.
std::string SensorYaml(const std::string& focal = "94.938",
                       const std::string& principal = "  principal_point: {col_px: 512.556, row_px: 497.985}\n",
                       const std::string& sensor = "A1") {
  return "sensor: " + sensor + "\n" +
         "camera:\n"
         "  focal_length_mm: " + focal + "\n" +
         "  pixel_pitch_mm: 0.013\n" + principal +
         "  width_px: 1024\n"
         "  height_px: 1024\n"
         "design_installation: {azimuth_deg: 185, elevation_deg: 40, roll_deg: 0}\n";
}

TEST(SensorConfigFile, BundledA1HasTableOneValues) {
  const auto loaded = LoadSensorConfig("config/sensors/a1.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  const SensorConfig& c = loaded.value;
  EXPECT_EQ(c.id, SensorId::kA1);
  EXPECT_DOUBLE_EQ(c.camera.focal_length_mm, 94.938);
  EXPECT_DOUBLE_EQ(c.camera.pixel_pitch_mm, 0.013);
  EXPECT_DOUBLE_EQ(c.camera.principal_point_col_px, 512.556);
  EXPECT_DOUBLE_EQ(c.camera.principal_point_row_px, 497.985);
  EXPECT_EQ(c.camera.width_px, 1024);
  EXPECT_DOUBLE_EQ(c.design_installation.azimuth_deg, 185.0);
  EXPECT_DOUBLE_EQ(c.design_installation.elevation_deg, 40.0);
  EXPECT_DOUBLE_EQ(c.design_installation.roll_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.magnitude_limit, 6.5);
  EXPECT_DOUBLE_EQ(c.blend_separation_px, 2.0);
}

TEST(SensorConfigFile, NavigationSelectionFollowsTheSensorConfig) {
  const auto loaded = ParseSensorConfig(SensorYaml() + "magnitude_limit: 5.5\nblend_separation_px: 3\n", "s.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  const SensorConfig& c = loaded.value;
  const NavigationStarParams params = NavigationStarParamsFor(c.magnitude_limit, c.camera.pixel_pitch_mm,
                                                              c.camera.focal_length_mm, c.blend_separation_px);
  EXPECT_DOUBLE_EQ(params.magnitude_limit, 5.5);
  // 3 px at 13 um / 94.938 mm = 3 x 28.244".
  EXPECT_NEAR(params.min_separation_rad / kArcsecToRad, 3 * 28.244, 0.01);
  const auto bad = ParseSensorConfig(SensorYaml() + "blend_separation_px: -1\n", "s.yaml");
  ASSERT_EQ(bad.errors.size(), 1u);
  EXPECT_EQ(bad.errors[0].key, "blend_separation_px");
}

TEST(SensorConfigFile, BundledA2HasTableOneValues) {
  const auto loaded = LoadSensorConfig("config/sensors/a2.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  const SensorConfig& c = loaded.value;
  EXPECT_EQ(c.id, SensorId::kA2);
  EXPECT_DOUBLE_EQ(c.camera.focal_length_mm, 94.948);
  EXPECT_DOUBLE_EQ(c.camera.principal_point_col_px, 508.235);
  EXPECT_DOUBLE_EQ(c.camera.principal_point_row_px, 460.915);
  EXPECT_DOUBLE_EQ(c.design_installation.azimuth_deg, 275.0);
  EXPECT_DOUBLE_EQ(c.design_installation.elevation_deg, 35.0);
}

TEST(EnvironmentConfigFile, BundledSiteIsThePaperDock) {
  const auto loaded = LoadEnvironmentConfig("config/site.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  EXPECT_NEAR(loaded.value.site.latitude_deg, 31.90, 1e-12);
  EXPECT_NEAR(loaded.value.site.longitude_deg, 120.26, 1e-12);
  EXPECT_NEAR(loaded.value.weather.temperature_c, 11.10, 1e-12);
  EXPECT_NEAR(loaded.value.weather.pressure_hpa, 1021.70, 1e-12);
}

TEST(FusionConfigFile, BundledFusionUsesBothSensorsWithTheirFilesBesideIt) {
  const auto loaded = LoadFusionConfig("config/fusion.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  ASSERT_EQ(loaded.value.heads.size(), 2u);
  EXPECT_EQ(loaded.value.heads[0].id, SensorId::kA1);
  EXPECT_EQ(loaded.value.heads[1].id, SensorId::kA2);
  EXPECT_EQ(loaded.value.heads[0].sensor_file, "config/sensors/a1.yaml");  // relative to the fusion file
  EXPECT_EQ(loaded.value.radar_mounts.size(), 2u);
}

TEST(SensorConfigFile, NegativeFocalLengthNamesFileLineKeyValueAndRange) {
  const auto loaded = ParseSensorConfig(SensorYaml("-94.9"), "bad.yaml");
  ASSERT_FALSE(loaded.ok());
  const ConfigError* error = FindError(loaded.errors, "camera.focal_length_mm");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->file, "bad.yaml");
  EXPECT_EQ(error->line, 3);
  EXPECT_EQ(error->value, "-94.9");
  EXPECT_EQ(error->allowed, "[1, 10000] mm");
  EXPECT_EQ(error->ToString(),
            "bad.yaml:3:20: camera.focal_length_mm: out of range (value -94.9; allowed [1, 10000] mm)");
}

// What no real camera has is refused, not computed with: a focal length of 1e-7 mm, a pixel
// of 1e-300 mm; and "key:" with nothing after it is an error, not a silent default.
TEST(SensorConfigFile, ImpossibleCameraValuesAndEmptyValuesAreRefused) {
  const auto tiny = ParseSensorConfig(SensorYaml("1e-7"), "bad.yaml");
  const ConfigError* focal = FindError(tiny.errors, "camera.focal_length_mm");
  ASSERT_NE(focal, nullptr) << tiny.ErrorText();
  EXPECT_EQ(focal->allowed, "[1, 10000] mm");
  std::string pitch = SensorYaml();
  pitch.replace(pitch.find("0.013"), 5, "1e-300");
  const auto small = ParseSensorConfig(pitch, "bad.yaml");
  const ConfigError* pixel = FindError(small.errors, "camera.pixel_pitch_mm");
  ASSERT_NE(pixel, nullptr) << small.ErrorText();
  EXPECT_EQ(pixel->allowed, "[0.0005, 0.1] mm");
  const auto empty = ParseSensorConfig(SensorYaml() + "magnitude_limit:\n", "bad.yaml");
  const ConfigError* value = FindError(empty.errors, "magnitude_limit");
  ASSERT_NE(value, nullptr) << empty.ErrorText();
  EXPECT_EQ(value->problem, "empty value");
  EXPECT_EQ(value->line, 9);
}

TEST(SensorConfigFile, MissingPrincipalPointIsNamed) {
  const auto loaded = ParseSensorConfig(SensorYaml("94.938", ""), "bad.yaml");
  const ConfigError* error = FindError(loaded.errors, "camera.principal_point");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->problem, "missing required key");
  EXPECT_EQ(error->line, 3);  // the camera map it belongs in
}

TEST(SensorConfigFile, UnknownSensorIdListsTheAllowedIds) {
  const auto loaded = ParseSensorConfig(SensorYaml("94.938",
                                                   "  principal_point: {col_px: 512.556, row_px: 497.985}\n",
                                                   "A9"),
                                        "bad.yaml");
  const ConfigError* error = FindError(loaded.errors, "sensor");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->line, 1);
  EXPECT_EQ(error->value, "A9");
  EXPECT_THAT(error->allowed, HasSubstr("A1"));
  EXPECT_THAT(error->allowed, HasSubstr("A2"));
}

TEST(SensorConfigFile, MisspeltKeyIsRejectedNotIgnored) {
  const auto loaded = ParseSensorConfig(SensorYaml() + "magnitude_limt: 6\n", "bad.yaml");
  const ConfigError* error = FindError(loaded.errors, "magnitude_limt");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->problem, "unknown key");
  EXPECT_EQ(error->line, 9);
  EXPECT_THAT(error->allowed, HasSubstr("magnitude_limit"));
}

// yaml-cpp would use the first of two values silently.
TEST(SensorConfigFile, ADuplicateKeyIsRefusedNamingBothLines) {
  std::string twice = SensorYaml();
  twice.insert(twice.find("  pixel_pitch_mm"), "  focal_length_mm: 50.0\n");
  const auto duplicated = ParseSensorConfig(twice, "bad.yaml");
  ASSERT_FALSE(duplicated.ok());
  const ConfigError* error = FindError(duplicated.errors, "camera.focal_length_mm");
  ASSERT_NE(error, nullptr) << duplicated.ErrorText();
  EXPECT_EQ(error->line, 4);
  EXPECT_EQ(error->problem, "duplicate key (first on line 3)");
  EXPECT_EQ(error->allowed, "each key once per map");
  EXPECT_EQ(error->ToString(),
            "bad.yaml:4:3: camera.focal_length_mm: duplicate key (first on line 3) (allowed each key once per map)");
  // At the top level too.
  const auto top = ParseSensorConfig(SensorYaml() + "sensor: A2\n", "bad.yaml");
  const ConfigError* sensor = FindError(top.errors, "sensor");
  ASSERT_NE(sensor, nullptr) << top.ErrorText();
  EXPECT_EQ(sensor->line, 9);
  EXPECT_EQ(sensor->problem, "duplicate key (first on line 1)");
}

TEST(SensorConfigFile, NonNumericValueIsNamed) {
  const auto loaded = ParseSensorConfig(SensorYaml("ninety"), "bad.yaml");
  const ConfigError* error = FindError(loaded.errors, "camera.focal_length_mm");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->problem, "not a number");
  EXPECT_EQ(error->value, "\"ninety\"");
}

TEST(SensorConfigFile, SyntaxErrorGivesLine) {
  const auto loaded = ParseSensorConfig("sensor: A1\ncamera: {focal_length_mm: 3\n", "bad.yaml");
  ASSERT_EQ(loaded.errors.size(), 1u);
  EXPECT_THAT(loaded.errors[0].problem, HasSubstr("YAML syntax error"));
  EXPECT_GT(loaded.errors[0].line, 0);
}

TEST(SensorConfigFile, MissingFileIsNamed) {
  const auto loaded = LoadSensorConfig("config/sensors/does-not-exist.yaml");
  ASSERT_EQ(loaded.errors.size(), 1u);
  EXPECT_THAT(loaded.errors[0].ToString(),
              HasSubstr("config/sensors/does-not-exist.yaml: cannot open"));
}

TEST(SensorConfigFile, AllErrorsAreReportedAtOnce) {
  std::string yaml = SensorYaml("-1");
  yaml += "effective_wavelength_um: 5\nrefraction_model: fancy\n";
  const auto loaded = ParseSensorConfig(yaml, "bad.yaml");
  EXPECT_NE(FindError(loaded.errors, "camera.focal_length_mm"), nullptr);
  EXPECT_NE(FindError(loaded.errors, "effective_wavelength_um"), nullptr);
  EXPECT_NE(FindError(loaded.errors, "refraction_model"), nullptr);
}

TEST(EnvironmentConfigFile, LatitudeOutOfRangeIsNamed) {
  const auto loaded = ParseEnvironmentConfig("site:\n  latitude_deg: 95\n  longitude_deg: 120\n", "site.yaml");
  const ConfigError* error = FindError(loaded.errors, "site.latitude_deg");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->line, 2);
  EXPECT_EQ(error->allowed, "[-90, 90] deg");
}

TEST(FusionConfigFile, UnknownHeadIsNamedWithIndex) {
  const auto loaded = ParseFusionConfig("heads:\n  - {id: A1, sensor: a1.yaml}\n  - {id: B7, sensor: b.yaml}\n", "fusion.yaml");
  const ConfigError* error = FindError(loaded.errors, "heads[1].id");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->value, "B7");
  EXPECT_EQ(error->line, 3);
}

TEST(FusionConfigFile, UnknownMotionKeyIsRefused) {
  const auto loaded = ParseFusionConfig("motion: {window_s: 0.5, degree: 2}\n", "fusion.yaml");
  EXPECT_NE(FindError(loaded.errors, "motion.degree"), nullptr) << loaded.ErrorText();
}

TEST(FusionConfigFile, AHeadsMountMotionIsReadAndChecked) {
  auto loaded = ParseFusionConfig(
      "heads:\n  - {id: A1, sensor: a1.yaml, mount_motion: {sigma_roll_arcsec: 63, sigma_y_arcsec: 7.1, sigma_z_arcsec: 5.9}}\n"
      "  - {id: A2, sensor: a2.yaml}\n",
      "fusion.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  EXPECT_DOUBLE_EQ(loaded.value.heads[0].mount_sigma_roll_arcsec, 63.0);
  EXPECT_DOUBLE_EQ(loaded.value.heads[0].mount_sigma_y_arcsec, 7.1);
  EXPECT_DOUBLE_EQ(loaded.value.heads[0].mount_sigma_z_arcsec, 5.9);
  EXPECT_DOUBLE_EQ(loaded.value.heads[1].mount_sigma_roll_arcsec, 0.0);
  loaded = ParseFusionConfig("heads:\n  - {id: A1, sensor: a1.yaml, mount_motion: {sigma_roll_arcsec: -1}}\n", "fusion.yaml");
  const ConfigError* error = FindError(loaded.errors, "heads[0].mount_motion.sigma_roll_arcsec");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_NE(error->allowed.find("3600"), std::string::npos) << error->allowed;
  loaded = ParseFusionConfig("heads:\n  - {id: A1, sensor: a1.yaml, mount_motion: {roll: 1}}\n", "fusion.yaml");
  EXPECT_NE(FindError(loaded.errors, "heads[0].mount_motion.roll"), nullptr) << loaded.ErrorText();
}

TEST(FusionConfigFile, MountInstallationErrorPointsAtTheMount) {
  const auto loaded = ParseFusionConfig(
      "radar_mounts:\n  - id: 1\n    name: r\n    installation: {azimuth_deg: 400, elevation_deg: 0}\n",
      "fusion.yaml");
  const ConfigError* error = FindError(loaded.errors, "radar_mounts[0].installation.azimuth_deg");
  ASSERT_NE(error, nullptr) << loaded.ErrorText();
  EXPECT_EQ(error->line, 4);
}

}  // namespace
}  // namespace astrodeck::io
