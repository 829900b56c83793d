// Frame folders: what the simulator writes reads back through the reader the pipeline
// uses, and bad folders fail with messages that name the file, line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <filesystem>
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

// Silently accepted before: a trailing comma (an extra, empty column), a hexadecimal float
// (strtod reads "0x1p-3" as 0.125), an infinite value and the year 0000.
TEST(FrameFolder, TrailingCommasHexadecimalFloatsAndImpossibleYearsAreRefused) {
  const std::string dir = TempDir("strict");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << FormatSessionYaml(DockSession());
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\na.png,2013-03-15T13:00:00.000Z,0.1,\n"
                                        "b.png,2013-03-15T13:00:00.100Z,0x1p-3\nc.png,2013-03-15T13:00:00.200Z,inf\n"
                                        "d.png,0000-01-01T00:00:00.000Z,0.1\ne.png,2013-03-15T13:00:00.400Z,+0.1\n";
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:2: wrong number of columns (value 4 columns; allowed 3)"));
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:3: exposure_s: out of range (value 0x1p-3"));
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:4: exposure_s: out of range (value inf"));
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:5: utc: year out of range (value 0000-01-01T00:00:00.000Z; allowed [1960, 2200])"));
  ASSERT_EQ(folder.value.frames.size(), 1u);  // only e.png, whose "+0.1" is a number
  EXPECT_EQ(folder.value.frames[0].exposure_s, 0.1);
}

// The same frame listed again would be counted again (frames used 50 for 5 frames, a sigma
// sqrt(10) too small): refused, naming both lines.
TEST(FrameFolder, ADuplicateFileOrEpochIsRefusedNamingBothLines) {
  const std::string dir = TempDir("duplicates");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << FormatSessionYaml(DockSession());
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\na.png,2013-03-15T13:00:00.000Z,0.1\n"
                                        "b.png,2013-03-15T13:00:00.100Z,0.1\na.png,2013-03-15T13:00:00.200Z,0.1\n"
                                        "c.png,2013-03-15T13:00:00.100Z,0.1\n";
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:4: file: duplicate file (first on line 2)"));
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv:5: utc: duplicate epoch (first on line 3)"));
  EXPECT_EQ(folder.value.frames.size(), 2u);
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

// A PNG header that claims 50000 x 50000 16-bit pixels (5 GB decoded) is refused from the
// header, before any decoding; so is a colour image.
TEST(FrameFolder, AnImageOfTheWrongSizeIsRefusedFromItsHeaderBeforeDecoding) {
  const std::string dir = TempDir("pngheader");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << FormatSessionYaml(DockSession());
  std::ofstream(dir + "/frames.csv") << "file,utc,exposure_s\nhuge.png,2013-03-15T13:00:00.000Z,0.1\n"
                                        "colour.png,2013-03-15T13:00:00.100Z,0.1\nok.png,2013-03-15T13:00:00.200Z,0.1\n";
  const auto header = [](std::uint32_t width, std::uint32_t height, int depth, int colour) {
    std::string h = "\x89PNG\r\n\x1a\n";
    h += std::string("\0\0\0\x0d", 4) + "IHDR";
    for (std::uint32_t v : {width, height}) {
      for (int shift = 24; shift >= 0; shift -= 8) h += static_cast<char>((v >> shift) & 0xff);
    }
    h += static_cast<char>(depth);
    h += static_cast<char>(colour);
    return h + std::string(64, '\0');  // the rest would be decoded only after the checks
  };
  std::ofstream(dir + "/huge.png", std::ios::binary) << header(50000, 50000, 16, 0);
  std::ofstream(dir + "/colour.png", std::ios::binary) << header(64, 48, 8, 2);
  ASSERT_TRUE(cv::imwrite(dir + "/ok.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(100))));
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  const ImageShape camera{64, 48};
  const FrameImage huge = LoadFrameImage(folder.value, folder.value.frames[0], &camera);
  EXPECT_FALSE(huge.ok);
  EXPECT_THAT(huge.error, HasSubstr("huge.png: image is 50000 x 50000 pixels, the camera's is 64 x 48 (refused before decoding)"));
  const FrameImage colour = LoadFrameImage(folder.value, folder.value.frames[1], &camera);
  EXPECT_FALSE(colour.ok);
  EXPECT_THAT(colour.error, HasSubstr("not a single-channel 8- or 16-bit PNG (bit depth 8, colour type 2"));
  const FrameImage ok = LoadFrameImage(folder.value, folder.value.frames[2], &camera);
  EXPECT_TRUE(ok.ok) << ok.error;
  EXPECT_EQ(ok.image.cols, 64);
}

// /dev/zero as frames.csv (through a link) or as a config would be read for ever: only
// regular files are read, and a config larger than any config is refused before parsing.
TEST(FrameFolder, ADeviceOrAnOversizedFileIsNeverRead) {
  const std::string dir = TempDir("devzero");
  ASSERT_TRUE(MakeDirectories(dir, nullptr));
  std::ofstream(dir + "/session.yaml") << FormatSessionYaml(DockSession());
  std::filesystem::create_symlink("/dev/zero", dir + "/frames.csv");
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_FALSE(folder.ok());
  EXPECT_THAT(folder.ErrorText(), HasSubstr("frames.csv: not a regular file"));

  const std::string other = TempDir("bigsession");
  ASSERT_TRUE(MakeDirectories(other, nullptr));
  std::ofstream(other + "/session.yaml") << FormatSessionYaml(DockSession()) << "# " << std::string(2 << 20, 'x') << "\n";
  std::ofstream(other + "/frames.csv") << "file,utc,exposure_s\n";
  const Loaded<FrameFolder> big = ReadFrameFolder(other);
  ASSERT_FALSE(big.ok());
  EXPECT_THAT(big.ErrorText(), HasSubstr("session.yaml: file too large"));
  EXPECT_THAT(big.ErrorText(), HasSubstr("at most 1048576 bytes"));
}

}  // namespace
}  // namespace astrodeck::io
