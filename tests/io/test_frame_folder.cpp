// Frame folders: what the simulator writes reads back through the reader the pipeline
// uses, and bad folders fail with messages that name the file, line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/frame_folder.hpp"

namespace astrodeck::io {
namespace {

using ::testing::HasSubstr;

std::string TempDir(const std::string& name) {
  return ::testing::TempDir() + "astrodeck_" + name + "_" + std::to_string(::getpid());
}

SessionInfo DockSession() {
  SessionInfo session;
  session.sensor = SensorId::kA2;
  session.site = {31.9, 120.26, 5.0};
  session.weather = {11.1, 1021.7, 0.5, 600.0};
  session.earth_orientation = {0.1835, 0.04092, 0.35815};
  session.reference_attitude = ReferenceAttitudeDeg{46.474586111, 0.0, 0.0};
  return session;
}

cv::Mat TestImage(int seed) {
  cv::Mat image(64, 48, CV_16UC1);
  cv::randu(image, cv::Scalar(0), cv::Scalar(65535));
  image.at<std::uint16_t>(0, 0) = static_cast<std::uint16_t>(seed);
  return image;
}

TEST(FrameFolder, TheReferenceSigmasAreOptionalAndReadBack) {
  const std::string dir = TempDir("refsigma");
  SessionInfo session = DockSession();
  session.reference_attitude->sigma_heading_arcsec = 2.0;
  session.reference_attitude->sigma_level_arcsec = 0.5;
  FrameFolderWriter writer;
  std::string error;
  ASSERT_TRUE(writer.Open(dir, session, false, &error)) << error;
  ASSERT_TRUE(writer.WriteFrame("frame_000000.png", {2013, 3, 15, 13, 0, 0.0}, 0.1, nullptr, TestImage(1), &error)) << error;
  ASSERT_TRUE(writer.Close(&error)) << error;
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  EXPECT_EQ(folder.value.session.reference_attitude->sigma_heading_arcsec, 2.0);
  EXPECT_EQ(folder.value.session.reference_attitude->sigma_level_arcsec, 0.5);
  // Without them: 0, not given.
  EXPECT_THAT(FormatSessionYaml(DockSession()), ::testing::Not(HasSubstr("sigma_heading_arcsec")));
}

TEST(FrameFolder, WrittenDockFolderReadsBackExactly) {
  const std::string dir = TempDir("dock");
  FrameFolderWriter writer;
  std::string error;
  ASSERT_TRUE(writer.Open(dir, DockSession(), false, &error)) << error;
  const cv::Mat a = TestImage(1), b = TestImage(2);
  ASSERT_TRUE(writer.WriteFrame("frame_000000.png", {2013, 3, 15, 13, 0, 0.0}, 0.1, nullptr, a, &error)) << error;
  ASSERT_TRUE(writer.WriteFrame("frame_000001.png", {2013, 3, 15, 13, 0, 0.1}, 0.1, nullptr, b, &error)) << error;
  ASSERT_TRUE(writer.Close(&error)) << error;

  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  EXPECT_EQ(folder.value.session.sensor, SensorId::kA2);
  ASSERT_TRUE(folder.value.session.reference_attitude.has_value());
  EXPECT_DOUBLE_EQ(folder.value.session.reference_attitude->heading_deg, 46.474586111);
  EXPECT_DOUBLE_EQ(folder.value.session.weather.pressure_hpa, 1021.7);
  ASSERT_EQ(folder.value.frames.size(), 2u);
  EXPECT_EQ(FormatIso8601Utc(folder.value.frames[1].utc), "2013-03-15T13:00:00.100Z");
  EXPECT_FALSE(folder.value.frames[0].position.has_value());
  const FrameImage image = LoadFrameImage(folder.value, folder.value.frames[1]);
  ASSERT_TRUE(image.ok) << image.error;
  EXPECT_EQ(cv::norm(image.image, b, cv::NORM_INF), 0.0);

  std::ifstream csv(dir + "/frames.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "file,utc,exposure_s");
}

TEST(FrameFolder, AtSeaFolderCarriesThePositionPerFrame) {
  const std::string dir = TempDir("sea");
  SessionInfo session = DockSession();
  session.reference_attitude.reset();
  FrameFolderWriter writer;
  std::string error;
  ASSERT_TRUE(writer.Open(dir, session, true, &error)) << error;
  const SiteConfig position{28.0012345678, 125.0023456789, 12.0};
  ASSERT_TRUE(writer.WriteFrame("f.png", {2024, 11, 20, 14, 0, 0.05}, 0.05, &position, TestImage(3), &error));
  ASSERT_TRUE(writer.Close(&error));
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  EXPECT_FALSE(folder.value.session.reference_attitude.has_value());
  ASSERT_TRUE(folder.value.frames[0].position.has_value());
  EXPECT_NEAR(folder.value.frames[0].position->latitude_deg, 28.0012345678, 1e-10);
  EXPECT_NEAR(folder.value.frames[0].position->longitude_deg, 125.0023456789, 1e-10);
}

TEST(FrameFolder, BadSessionNamesTheKey) {
  const std::string dir = TempDir("badsession");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << "sensor: A1\nsite: {latitude_deg: 31.9, longitude_deg: 120.26, height_m: 5}\n"
                                          "weather: {temperature_c: 11.1, relative_humidity: 0.5}\n"
                                          "earth_orientation: {dut1_s: 0, xp_arcsec: 0, yp_arcsec: 0}\n";
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\n";
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_THAT(folder.ErrorText(), HasSubstr("session.yaml:3"));
  EXPECT_THAT(folder.ErrorText(), HasSubstr("weather.pressure_hpa: missing required key"));
}

TEST(FrameFolder, BadCsvLineNamesLineAndColumn) {
  const std::string dir = TempDir("badcsv");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << FormatSessionYaml(DockSession());
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\na.png,2013-03-15T13:00:00.000Z,0.1\n"
                                        "b.png,2013-03-15 13:00:00.1,0.1\nc.png,2013-03-15T13:00:00.200Z,-1\n";
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:3: utc: not a UTC time"));
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:4: exposure_s: out of range"));
  EXPECT_EQ(folder.value.frames.size(), 1u);  // the good line is kept
}

TEST(FrameFolder, CorruptOrMissingImageIsAResultNotACrash) {
  const std::string dir = TempDir("corrupt");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << FormatSessionYaml(DockSession());
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\nbad.png,2013-03-15T13:00:00.000Z,0.1\n"
                                        "gone.png,2013-03-15T13:00:00.100Z,0.1\n";
  std::ofstream(dir + "/bad.png") << "\x89PNG\r\n\x1a\nthis is not a png";
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  const FrameImage bad = LoadFrameImage(folder.value, folder.value.frames[0]);
  EXPECT_FALSE(bad.ok);
  EXPECT_THAT(bad.error, HasSubstr("bad.png"));
  const FrameImage gone = LoadFrameImage(folder.value, folder.value.frames[1]);
  EXPECT_FALSE(gone.ok);
  EXPECT_THAT(gone.error, HasSubstr("gone.png: missing"));
}

}  // namespace
}  // namespace astrodeck::io
