// Files around the pipeline: the `pipeline:` section of a sensor file, the identification
// database cache, and the calibration file (format, atomic write, validation on read).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/identification_cache.hpp"

namespace astrodeck::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "astrodeck_io_" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string SensorWithPipeline(const std::string& pipeline) {
  std::string text = Slurp("config/sensors/a1.yaml");
  text = text.substr(0, text.find("pipeline:"));
  return text + pipeline;
}

TEST(SensorPipelineSection, BundledSensorsCarryTheirPipelineSettings) {
  const Loaded<SensorSetup> a1 = LoadSensorSetup("config/sensors/a1.yaml");
  ASSERT_TRUE(a1.ok()) << a1.ErrorText();
  EXPECT_DOUBLE_EQ(a1.value.pipeline.extraction.saturation_adu, 60000.0);
  EXPECT_TRUE(a1.value.pipeline.tracking.enabled);
  EXPECT_NEAR(a1.value.pipeline.identification.pair_tolerance_rad / kArcsecToRad, 60.0, 1e-9);
  EXPECT_TRUE(LoadSensorSetup("config/sensors/a2.yaml").ok());
}

TEST(SensorPipelineSection, AbsentSectionTakesTheDefaults) {
  const Loaded<SensorSetup> setup = ParseSensorSetup(SensorWithPipeline(""), "s.yaml");
  ASSERT_TRUE(setup.ok()) << setup.ErrorText();
  EXPECT_EQ(setup.value.pipeline.tracking.min_tracked_stars, TrackingConfig{}.min_tracked_stars);
}

TEST(SensorPipelineSection, UnknownKeysAndBadValuesAreNamed) {
  const Loaded<SensorSetup> setup = ParseSensorSetup(
      SensorWithPipeline("pipeline:\n  tracking: {enabled: yes, coarse_gate: 20}\n  noise: {systematic_arcsec: -1}\n"),
      "s.yaml");
  ASSERT_FALSE(setup.ok());
  const std::string text = setup.ErrorText();
  EXPECT_THAT(text, HasSubstr("pipeline.tracking.coarse_gate"));
  EXPECT_THAT(text, HasSubstr("pipeline.noise.systematic_arcsec"));
  EXPECT_THAT(text, HasSubstr("s.yaml:"));
  // LoadSensorConfig reports the same errors.
  EXPECT_FALSE(ParseSensorConfig(
                   SensorWithPipeline("pipeline:\n  noise: {systematic_arcsec: -1}\n"), "s.yaml")
                   .ok());
}

TEST(SensorPipelineSection, HotPixelsAreColumnRowPairs) {
  const Loaded<SensorSetup> good =
      ParseSensorSetup(SensorWithPipeline("pipeline:\n  extraction: {hot_pixels: [[10, 20], [511, 3]]}\n"), "s.yaml");
  ASSERT_TRUE(good.ok()) << good.ErrorText();
  ASSERT_EQ(good.value.pipeline.hot_pixels.size(), 2u);
  EXPECT_EQ(good.value.pipeline.hot_pixels[1], cv::Point(511, 3));
  const Loaded<SensorSetup> bad =
      ParseSensorSetup(SensorWithPipeline("pipeline:\n  extraction: {hot_pixels: [[10, 20, 3]]}\n"), "s.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.ErrorText(), HasSubstr("pipeline.extraction.hot_pixels[0]"));
}

struct CatalogFixture {
  StarCatalog catalog;
  NavigationStarParams params = NavigationStarParamsFor(5.0, 0.013, 94.938);
  double separation = 11.5 * kDegToRad;
  CatalogFixture() {
    auto loaded = LoadCatalog("data/hipparcos_nav_v75.csv");
    EXPECT_TRUE(loaded.ok());
    catalog = std::move(loaded.value);
  }
};

TEST(IdentificationCache, SecondLoadComesFromDiskAndEqualsTheBuild) {
  const CatalogFixture f;
  const std::string dir = TempDir("cache");
  const CachedDatabase built = LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, dir);
  EXPECT_FALSE(built.from_cache);
  EXPECT_TRUE(built.note.empty()) << built.note;
  ASSERT_TRUE(fs::exists(built.path));
  const CachedDatabase loaded = LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, dir);
  EXPECT_TRUE(loaded.from_cache);
  ASSERT_EQ(loaded.database.stars.size(), built.database.stars.size());
  ASSERT_EQ(loaded.database.pairs.size(), built.database.pairs.size());
  EXPECT_EQ(loaded.database.k_vector, built.database.k_vector);
  EXPECT_EQ(loaded.database.neighbours, built.database.neighbours);
  for (std::size_t i = 0; i < built.database.pairs.size(); i += 97) {
    EXPECT_EQ(loaded.database.pairs[i].angle_rad, built.database.pairs[i].angle_rad);
    EXPECT_EQ(loaded.database.pairs[i].a, built.database.pairs[i].a);
  }
  EXPECT_EQ(loaded.database.stars[5].hip, built.database.stars[5].hip);
  EXPECT_EQ(loaded.database.stars[5].u_icrs, built.database.stars[5].u_icrs);
}

TEST(IdentificationCache, KeyFollowsCatalogAndParameters) {
  const CatalogFixture f;
  const std::uint64_t key = IdentificationCacheKey(f.catalog, f.params, f.separation);
  EXPECT_EQ(key, IdentificationCacheKey(f.catalog, f.params, f.separation));
  NavigationStarParams fainter = f.params;
  fainter.magnitude_limit += 0.1;
  EXPECT_NE(key, IdentificationCacheKey(f.catalog, fainter, f.separation));
  EXPECT_NE(key, IdentificationCacheKey(f.catalog, f.params, f.separation * 1.01));
  std::vector<CatalogStar> stars = f.catalog.stars();
  stars[100].ra_rad += 1e-9;
  EXPECT_NE(key, IdentificationCacheKey(StarCatalog(stars), f.params, f.separation));
}

TEST(IdentificationCache, CorruptFileIsRebuiltWithANote) {
  const CatalogFixture f;
  const std::string dir = TempDir("corrupt");
  const CachedDatabase built = LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, dir);
  std::string bytes = Slurp(built.path);
  bytes[bytes.size() / 2] ^= 0x5a;
  { std::ofstream(built.path, std::ios::binary | std::ios::trunc) << bytes; }
  const CachedDatabase rebuilt = LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, dir);
  EXPECT_FALSE(rebuilt.from_cache);
  EXPECT_THAT(rebuilt.note, HasSubstr("checksum"));
  EXPECT_EQ(rebuilt.database.pairs.size(), built.database.pairs.size());
  EXPECT_TRUE(LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, dir).from_cache);
  // Truncated: also rejected.
  { std::ofstream(built.path, std::ios::binary | std::ios::trunc) << bytes.substr(0, 100); }
  EXPECT_FALSE(LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, dir).from_cache);
}

TEST(IdentificationCache, UnwritableDirectoryStillGivesADatabase) {
  const CatalogFixture f;
  const CachedDatabase db = LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, "/proc/astrodeck-no");
  EXPECT_FALSE(db.from_cache);
  EXPECT_FALSE(db.database.empty());
  EXPECT_THAT(db.note, HasSubstr("not written"));
  EXPECT_TRUE(LoadOrBuildIdentificationDatabase(f.catalog, f.params, f.separation, "").path.empty());
}

InstallationCalibration SampleCalibration() {
  InstallationCalibration c;
  c.sensor = SensorId::kA2;
  c.angles = {274.9246 * kDegToRad, 35.1031 * kDegToRad, 0.0789 * kDegToRad};
  c.R_deck_from_sensor = DeckFromSensor(c.angles);
  c.std_arcsec = {4.1, 3.2, 20.5};
  c.sigma_arcsec = {0.3, 0.25, 1.5};
  c.covariance_sensor = Mat3::Identity() * 1e-12;
  c.frames_used = 118;
  c.frames_rejected = 2;
  c.stars_used = 2400;
  c.reference_attitude = {46.474586111 * kDegToRad, 0.0, 0.0};
  c.reference_sigma_heading_arcsec = 1.5;
  c.reference_sigma_level_arcsec = 0.7;
  c.refraction_model = RefractionModel::kPaper;
  c.first_utc = ParseIso8601Utc("2013-03-15T13:00:00.000Z").utc;
  c.last_utc = ParseIso8601Utc("2013-03-15T13:00:11.900Z").utc;
  return c;
}

TEST(CalibrationFile, RoundTripsEveryField) {
  const std::string path = TempDir("cal") + "/cal.yaml";
  const InstallationCalibration c = SampleCalibration();
  std::string error;
  ASSERT_TRUE(WriteCalibrationFile(path, c, &error)) << error;
  const Loaded<InstallationCalibration> read = ReadCalibrationFile(path);
  ASSERT_TRUE(read.ok()) << read.ErrorText();
  EXPECT_EQ(read.value.sensor, SensorId::kA2);
  EXPECT_LT(RotationAngleBetween(read.value.R_deck_from_sensor, c.R_deck_from_sensor), 1e-15);
  EXPECT_EQ(read.value.reference_sigma_heading_arcsec, 1.5);
  EXPECT_EQ(read.value.reference_sigma_level_arcsec, 0.7);
  EXPECT_NEAR(read.value.angles.azimuth_rad, c.angles.azimuth_rad, 1e-13);
  EXPECT_DOUBLE_EQ(read.value.std_arcsec.roll, 20.5);
  EXPECT_DOUBLE_EQ(read.value.sigma_arcsec.elevation, 0.25);
  EXPECT_EQ(read.value.frames_used, 118);
  EXPECT_EQ(read.value.stars_used, 2400);
  EXPECT_EQ(read.value.refraction_model, RefractionModel::kPaper);
  EXPECT_NEAR(read.value.reference_attitude.heading_rad, c.reference_attitude.heading_rad, 1e-13);
  EXPECT_EQ(FormatIso8601Utc(read.value.last_utc), "2013-03-15T13:00:11.900Z");
  EXPECT_DOUBLE_EQ(read.value.covariance_sensor(1, 1), 1e-12);
}

TEST(CalibrationFile, RewriteKeepsThePreviousAsBak) {
  const std::string path = TempDir("bak") + "/cal.yaml";
  InstallationCalibration c = SampleCalibration();
  std::string error;
  ASSERT_TRUE(WriteCalibrationFile(path, c, &error)) << error;
  c.frames_used = 7;
  ASSERT_TRUE(WriteCalibrationFile(path, c, &error)) << error;
  EXPECT_EQ(ReadCalibrationFile(path).value.frames_used, 7);
  EXPECT_EQ(ReadCalibrationFile(path + ".bak").value.frames_used, 118);
}

TEST(CalibrationFile, ANonOrthonormalMatrixIsRefusedOnWriteAndRead) {
  const std::string path = TempDir("bad") + "/cal.yaml";
  InstallationCalibration c = SampleCalibration();
  c.R_deck_from_sensor(0, 0) += 1e-4;
  std::string error;
  EXPECT_FALSE(WriteCalibrationFile(path, c, &error));
  EXPECT_THAT(error, HasSubstr("not a rotation"));
  EXPECT_FALSE(fs::exists(path));
  std::string text = FormatCalibrationYaml(SampleCalibration());
  const auto at = text.find("matrix:\n  - [") + 12;
  text.replace(at, 1, "[0.5");
  const Loaded<InstallationCalibration> read = ParseCalibrationYaml(text, "cal.yaml");
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.ErrorText(), HasSubstr("cal.yaml:"));
  EXPECT_THAT(read.ErrorText(), HasSubstr("matrix"));
}

TEST(CalibrationFile, AnglesThatDisagreeWithTheMatrixAreRefused) {
  std::string text = FormatCalibrationYaml(SampleCalibration());
  const auto at = text.find("roll_deg: ");
  text.replace(at, text.find('\n', at) - at, "roll_deg: 0.1");
  const Loaded<InstallationCalibration> read = ParseCalibrationYaml(text, "cal.yaml");
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.ErrorText(), HasSubstr("angles disagree with the matrix"));
}

TEST(CalibrationFile, MissingKeysAreNamed) {
  const Loaded<InstallationCalibration> read = ParseCalibrationYaml("sensor: A1\nazimuth_deg: 1\n", "cal.yaml");
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.ErrorText(), HasSubstr("elevation_deg"));
  EXPECT_THAT(read.ErrorText(), HasSubstr("matrix"));
}

}  // namespace
}  // namespace astrodeck::io
