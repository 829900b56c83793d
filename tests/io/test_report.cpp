// The report page from typed inputs (no files): the verdict follows the limits, every section
// appears when its input is given, text is escaped, and the snapshot is an inline image.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "astrodeck/report/report.hpp"

namespace astrodeck::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

HeadCalibration Head(SensorId id, double sigma_roll_arcsec, int frames) {
  HeadCalibration head;
  head.file = std::string("cal-") + SensorIdName(id) + ".yaml";
  InstallationCalibration& c = head.calibration;
  c.sensor = id;
  c.angles = {185.0 * kDegToRad, 39.0 * kDegToRad, 0.0};
  c.R_deck_from_sensor = DeckFromSensor(c.angles);
  c.sigma_arcsec = {0.3, 0.4, sigma_roll_arcsec};
  c.std_arcsec = {6.0, 7.0, 50.0};
  c.frames_used = frames;
  return head;
}

TEST(Report, TheVerdictFollowsTheLimits) {
  ReportInputs in;
  in.calibrations = {Head(SensorId::kA1, 4.0, 120), Head(SensorId::kA2, 4.0, 120)};
  std::vector<Verdict> verdicts = Judge(in);
  ASSERT_EQ(verdicts.size(), 8u);  // 3 sigmas and the frames, per head
  for (const Verdict& v : verdicts) EXPECT_TRUE(v.pass) << v.what;
  EXPECT_THAT(RenderReportHtml(in), HasSubstr("ACCEPTED: every check passes"));
  in.calibrations[1] = Head(SensorId::kA2, 12.0, 120);  // roll sigma above 10"
  verdicts = Judge(in);
  EXPECT_FALSE(verdicts[6].pass);
  EXPECT_EQ(verdicts[6].what, "A2 installation roll sigma");
  EXPECT_THAT(RenderReportHtml(in), HasSubstr("NOT ACCEPTED"));
  in.limits.installation_sigma_arcsec.roll = 15.0;
  EXPECT_TRUE(Judge(in)[6].pass);
}

TEST(Report, FusedSigmasAndAlarmsAreJudged) {
  ReportInputs in;
  FusedRow row;
  row.status = "fused";
  row.ship = ShipAttitudeAngles{};
  row.sigma_arcsec = {0.5, 0.4, 12.0};
  in.fused = {row, row, row};
  in.alignment = {{UtcTime{}, "A1-A2", 61.0, 2.0, true}};
  const std::vector<Verdict> verdicts = Judge(in);
  ASSERT_EQ(verdicts.size(), 4u);
  EXPECT_TRUE(verdicts[0].pass);   // heading
  EXPECT_FALSE(verdicts[2].pass);  // roll 12" > 10"
  EXPECT_FALSE(verdicts[3].pass);
  EXPECT_EQ(verdicts[3].measured, "A1-A2");
}

TEST(Report, TextIsEscapedAndTheSnapshotIsInline) {
  ReportInputs in;
  in.title = "dock <night> & \"sea\"";
  in.calibrations = {Head(SensorId::kA1, 4.0, 120)};
  Snapshot s;
  s.head = SensorId::kA1;
  s.frame = "A1/f<1>.png";
  s.image = cv::Mat(48, 64, CV_16UC1, cv::Scalar(300));
  s.image.at<std::uint16_t>(20, 30) = 30000;
  s.stars = {{30.0, 20.0, 32349, -1.46, false}};
  in.snapshots = {s};
  const std::string html = RenderReportHtml(in);
  EXPECT_THAT(html, HasSubstr("dock &lt;night&gt; &amp; &quot;sea&quot;"));
  EXPECT_THAT(html, Not(HasSubstr("<night>")));
  EXPECT_THAT(html, HasSubstr("A1/f&lt;1&gt;.png"));
  EXPECT_THAT(html, HasSubstr("href=\"data:image/png;base64,iVBORw0KGgo"));  // a PNG's signature in base64
  EXPECT_THAT(html, HasSubstr("HIP 32349, V -1.5"));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
}

}  // namespace
}  // namespace astrodeck::report
