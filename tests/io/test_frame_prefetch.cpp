// Images decoded ahead in worker threads come out in frame order, each exactly what the
// sequential loader gives (bad and missing images included), and stopping early is clean.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "astrodeck/io/frame_folder.hpp"
#include "astrodeck/io/frame_prefetch.hpp"

namespace astrodeck::io {
namespace {

constexpr int kFrames = 24;

// A folder of kFrames distinct 48 x 64 images; frame 7 is not a PNG and frame 13 is missing.
std::string WriteFolder(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "astrodeck_prefetch_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  SessionInfo session;
  session.sensor = SensorId::kA1;
  session.site = {31.9, 120.26, 5.0};
  FrameFolderWriter writer;
  std::string error;
  EXPECT_TRUE(writer.Open(dir, session, false, &error)) << error;
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat image(64, 48, CV_16UC1);
    cv::randu(image, cv::Scalar(0), cv::Scalar(65535));
    image.at<std::uint16_t>(0, 0) = static_cast<std::uint16_t>(i);
    const std::string file = "frame_" + std::to_string(100 + i) + ".png";
    EXPECT_TRUE(writer.WriteFrame(file, {2013, 3, 15, 13, 0, 0.1 * i}, 0.1, nullptr, image, &error)) << error;
  }
  EXPECT_TRUE(writer.Close(&error)) << error;
  std::ofstream(dir + "/frame_107.png", std::ios::trunc) << "\x89PNG\r\n\x1a\nnot a png at all, truncated";
  std::filesystem::remove(dir + "/frame_113.png");
  return dir;
}

TEST(FramePrefetcher, GivesEveryFrameInOrderExactlyAsTheSequentialLoader) {
  const std::string dir = WriteFolder("order");
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  ASSERT_EQ(folder.value.frames.size(), static_cast<std::size_t>(kFrames));
  const ImageShape shape{48, 64};
  for (const int workers : {1, 3}) {
    FramePrefetcher prefetch(folder.value, shape, workers, 2);
    for (std::size_t i = 0; i < folder.value.frames.size(); ++i) {
      const PrefetchedImage got = prefetch.Take(i);
      const FrameImage expected = LoadFrameImage(folder.value, folder.value.frames[i], &shape);
      ASSERT_EQ(got.image.ok, expected.ok) << "frame " << i << ": " << got.image.error;
      EXPECT_EQ(got.image.error, expected.error) << "frame " << i;
      EXPECT_GE(got.decode_ms, 0.0);
      if (expected.ok) {
        EXPECT_EQ(cv::norm(got.image.image, expected.image, cv::NORM_INF), 0.0) << "frame " << i;
        EXPECT_EQ(got.image.image.at<std::uint16_t>(0, 0), i) << "frame " << i;
      }
    }
  }
  // The bad ones are named, as the sequential loader names them.
  FramePrefetcher again(folder.value, shape, 2, 4);
  for (std::size_t i = 0; i < 7; ++i) (void)again.Take(i);
  EXPECT_NE(again.Take(7).image.error.find("frame_107.png"), std::string::npos);
  for (std::size_t i = 8; i < 13; ++i) (void)again.Take(i);
  EXPECT_NE(again.Take(13).image.error.find("frame_113.png: missing"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// A run that stops after two frames (a command that fails mid-folder) ends its workers,
// which are blocked on the look-ahead limit, without taking the rest.
TEST(FramePrefetcher, StopsCleanlyWhenFramesAreLeftUntaken) {
  const std::string dir = WriteFolder("early");
  const Loaded<FrameFolder> folder = ReadFrameFolder(dir);
  ASSERT_TRUE(folder.ok()) << folder.ErrorText();
  {
    FramePrefetcher prefetch(folder.value, ImageShape{48, 64}, 3, 2);
    EXPECT_TRUE(prefetch.Take(0).image.ok);
    EXPECT_TRUE(prefetch.Take(1).image.ok);
  }  // the destructor joins the workers; a hang here fails the test by its timeout
  { FramePrefetcher untouched(folder.value, ImageShape{48, 64}, 2, 3); }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace astrodeck::io
