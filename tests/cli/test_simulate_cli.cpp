// `astrodeck simulate --out` as a real process; its folders read back through the reader
// the pipeline uses, and the images have stars where the truth file says.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "cli_runner.hpp"

#include "astrodeck/io/frame_folder.hpp"
#include "astrodeck/io/truth_file.hpp"

namespace {

using ::testing::HasSubstr;

using astrodeck::testing::RunAstrodeck;

TEST(SimulateCli, DockFoldersReadBackAndStarsSitAtTheirTruthPixels) {
  const std::string out = ::testing::TempDir() + "astrodeck_sim_" + std::to_string(::getpid());
  const auto run = RunAstrodeck("simulate config/scenarios/paper-dock.yaml --frames 3 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.err;

  const astrodeck::io::Loaded<astrodeck::io::TruthRun> truth = astrodeck::io::ReadTruthFile(out + "/truth.yaml");
  ASSERT_TRUE(truth.ok()) << truth.ErrorText();
  ASSERT_EQ(truth.value.sensors.size(), 2u);
  EXPECT_TRUE(truth.value.dock);
  for (const astrodeck::io::TruthSensorRecord& sensor : truth.value.sensors) {
    const auto folder = astrodeck::io::ReadFrameFolder(out + "/" + sensor.folder);
    ASSERT_TRUE(folder.ok()) << folder.ErrorText();
    EXPECT_EQ(folder.value.session.sensor, sensor.sensor);
    ASSERT_TRUE(folder.value.session.reference_attitude.has_value());
    EXPECT_NEAR(folder.value.session.reference_attitude->heading_deg, 46.474586111, 1e-9);
    ASSERT_EQ(folder.value.frames.size(), 3u);
    ASSERT_EQ(sensor.frames.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      const auto image = astrodeck::io::LoadFrameImage(folder.value, folder.value.frames[k]);
      ASSERT_TRUE(image.ok) << image.error;
      ASSERT_EQ(image.image.type(), CV_16UC1);
      EXPECT_EQ(image.image.cols, 1024);
      const auto& stars = sensor.frames[k].stars;
      ASSERT_GT(stars.size(), 10u);
      // Bright stars (V < 6) stand well above the background at their truth pixel.
      int checked = 0;
      for (const auto& star : stars) {
        if (star.v_mag > 6.0 || star.col_px < 2 || star.row_px < 2 || star.col_px > 1021 || star.row_px > 1021) continue;
        const int col = static_cast<int>(std::lround(star.col_px));
        const int row = static_cast<int>(std::lround(star.row_px));
        EXPECT_GT(image.image.at<std::uint16_t>(row, col), 600) << "HIP " << star.hip;
        ++checked;
      }
      EXPECT_GT(checked, 3);
      EXPECT_EQ(astrodeck::FormatIso8601Utc(folder.value.frames[k].utc),
                astrodeck::FormatIso8601Utc(sensor.frames[k].utc));
    }
  }
}

TEST(SimulateCli, BadScenarioNamesFileLineAndKey) {
  const std::string path = ::testing::TempDir() + "astrodeck_bad_scenario.yaml";
  std::ofstream(path) << "name: x\nmode: dock\nstart_utc: 2013-03-15T13:00:00Z\nframe_rate_hz: 500\n"
                         "track: {latitude_deg: 31.9, longitude_deg: 120.26}\nattitude: {heading_deg: 46}\n"
                         "sensors: []\n";
  const auto run = RunAstrodeck("simulate " + path + " --out /tmp/never");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr(path + ":4:16: frame_rate_hz: out of range"));
  EXPECT_THAT(run.err, HasSubstr("sensors: out of range"));
}

TEST(SimulateCli, OutAndPublishAreExclusive) {
  EXPECT_EQ(RunAstrodeck("simulate config/scenarios/paper-dock.yaml").exit_code, 2);
  EXPECT_EQ(RunAstrodeck("simulate config/scenarios/paper-dock.yaml --out /tmp/x --publish").exit_code, 2);
}

// --repeat plays prerendered frames again: anything else is refused before any work, by name.
TEST(SimulateCli, RepeatNeedsPublishAndPrerenderAndARange) {
  const auto folder = RunAstrodeck("simulate config/scenarios/paper-dock.yaml --out /tmp/never --repeat 2");
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_THAT(folder.err, HasSubstr("--repeat needs --publish --prerender"));
  const auto live = RunAstrodeck("simulate config/scenarios/paper-dock.yaml --publish --repeat 2");
  EXPECT_EQ(live.exit_code, 2);
  EXPECT_THAT(live.err, HasSubstr("--repeat needs --publish --prerender"));
  const auto range = RunAstrodeck("simulate config/scenarios/paper-dock.yaml --publish --prerender --repeat 0");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_THAT(range.err, HasSubstr("repeat"));
}

}  // namespace
