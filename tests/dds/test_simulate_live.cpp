// Live mode: a real `astrodeck simulate --publish` process feeds a subscriber in this
// process over Fast DDS (shared memory), as the sensor services will be fed by cameras.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

TEST(SimulateLive, PublishesFramesPositionWeatherAndReferenceInDock) {
  const std::uint32_t domain = test::TestDomainId();
  const Participant participant(test::LocalParticipantOptions(domain));
  Reader<msg::RawImage> images(participant, topics::kRawImage);
  Reader<msg::Weather> weather(participant, topics::kWeather);
  Reader<msg::ReferenceAttitude> reference(participant, topics::kReferenceAttitude);
  Reader<msg::ShipPosition> positions(participant, topics::kShipPosition);

  constexpr int kFrames = 5;
  test::ChildProcess simulate({ASTRODECK_EXE, "simulate", "config/scenarios/paper-dock.yaml", "--publish",
                               "--domain", std::to_string(domain), "--dds-profile", kParticipantProfileLocal,
                               "--rate", "2", "--frames", std::to_string(kFrames), "--wait-for-readers", "2"});

  std::map<std::uint32_t, std::set<std::uint64_t>> frames_by_sensor;
  std::map<std::uint32_t, std::int64_t> last_stamp;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  int received = 0;
  // Raw images are KEEP_LAST 2 (a live sensor wants the newest frame, not a backlog): on a
  // loaded machine a reader that falls behind loses a frame, so the loop ends at the deadline
  // or when the publisher has finished.
  while (received < 2 * kFrames && std::chrono::steady_clock::now() < deadline &&
         (simulate.Running() || images.WaitForData(std::chrono::milliseconds(500)))) {
    if (!images.WaitForData(std::chrono::milliseconds(200))) continue;
    for (const msg::RawImage& image : images.TakeAll()) {
      ++received;
      EXPECT_EQ(image.width(), 1024u);
      EXPECT_EQ(image.height(), 1024u);
      EXPECT_EQ(image.encoding(), msg::ENCODING_MONO16);
      EXPECT_DOUBLE_EQ(image.exposure_s(), 0.1);
      std::string error;
      const cv::Mat pixels = ImageFromMsg(image, &error);
      ASSERT_FALSE(pixels.empty()) << error;
      double min = 0, max = 0;
      cv::minMaxLoc(pixels, &min, &max);
      EXPECT_GT(max, min + 1000) << "no star in frame " << image.frame_seq();
      frames_by_sensor[image.sensor_id()].insert(image.frame_seq());
      // 10 Hz from 2013-03-15T13:00:00Z (1363352400 s), in order per sensor.
      EXPECT_EQ(image.utc_unix_ns(), 1363352400000000000LL + static_cast<std::int64_t>(image.frame_seq()) * 100000000LL);
      if (last_stamp.count(image.sensor_id()) != 0) {
        EXPECT_GT(image.utc_unix_ns(), last_stamp[image.sensor_id()]);
      }
      last_stamp[image.sensor_id()] = image.utc_unix_ns();
    }
  }
  EXPECT_GE(received, 2 * kFrames - 2);
  EXPECT_GE(frames_by_sensor[msg::SENSOR_ID_A1].size(), static_cast<std::size_t>(kFrames - 1));
  EXPECT_GE(frames_by_sensor[msg::SENSOR_ID_A2].size(), static_cast<std::size_t>(kFrames - 1));

  const auto last_weather = weather.WaitAndTakeOne(std::chrono::seconds(5));
  ASSERT_TRUE(last_weather.has_value());
  EXPECT_DOUBLE_EQ(last_weather->pressure_hpa(), 1021.70);
  const auto truth = reference.WaitAndTakeOne(std::chrono::seconds(5));
  ASSERT_TRUE(truth.has_value());
  EXPECT_NEAR(truth->heading_deg(), 46.474586111, 1e-9);
  const auto position = positions.WaitAndTakeOne(std::chrono::seconds(5));
  ASSERT_TRUE(position.has_value());
  EXPECT_NEAR(position->latitude_deg(), 31.90, 1e-9);

  for (int i = 0; i < 100 && simulate.Running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int status = simulate.Stop(std::chrono::seconds(5));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "simulate exit status " << status;
}

}  // namespace
}  // namespace astrodeck::dds
