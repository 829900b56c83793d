// `astrodeck report` end to end on the solve_data fixture: both heads calibrated from the
// dock folders (with their per-frame tables), solved and fused at sea, then the report, which
// is rendered by headless Chromium (Debian's chromium, installed by tools/setup.sh) to a PNG
// kept in build/test-artifacts/report.png.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>

#include "cli_runner.hpp"
#include "solve_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace astrodeck::testing;

const char* const kHeadings[] = {"Summary", "Dock calibration: the angles per frame", "Ship attitude over time",
                                 "Star counts and residuals over time", "Head-alignment monitor",
                                 "Star fields: the identified stars on the actual images", "Inputs"};

// The report of the fixture's dock and sea runs, made once per test binary.
struct Made {
  std::string dir;
  std::string html;
  RunResult run;
};
const Made& Report() {
  static const Made made = [] {
    Made m;
    m.dir = ::testing::TempDir() + "astrodeck_report_" + std::to_string(::getpid());
    fs::remove_all(m.dir);
    fs::create_directories(m.dir);
    const std::string& d = m.dir;
    for (const char* head : {"A1", "A2"}) {
      const std::string sensor = std::string("config/sensors/") + (head[1] == '1' ? "a1" : "a2") + ".yaml";
      RunResult r = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/" + head + " --sensor " + sensor +
                                 " --summary-only --out " + d + "/cal-" + head + ".yaml --frames-csv " + d + "/cal-" +
                                 head + "-frames.csv" + CacheOption());
      if (r.exit_code != 0) throw std::runtime_error("calibrate: " + r.err);
      r = RunAstrodeck("solve " + SolveDataDir() + "/sea/" + head + " --sensor " + sensor + " --calibration " + d + "/cal-" +
                       head + ".yaml --out " + d + "/solve-" + head + ".csv" + CacheOption());
      if (r.exit_code != 0) throw std::runtime_error("solve: " + r.err);
    }
    RunResult r = RunAstrodeck("fuse --config config/fusion.yaml --input A1=" + SolveDataDir() + "/sea/A1 --input A2=" +
                               SolveDataDir() + "/sea/A2 --calibration A1=" + d + "/cal-A1.yaml --calibration A2=" + d +
                               "/cal-A2.yaml --rates " + SolveDataDir() + "/sea/rates.csv --out " + d +
                               "/fused.csv --alignment " + d + "/alignment.csv" + CacheOption());
    if (r.exit_code != 0) throw std::runtime_error("fuse: " + r.err);
    m.run = RunAstrodeck("report --calibration " + d + "/cal-A1.yaml --calibration " + d +
                         "/cal-A2.yaml --calibration-frames A1=" + d + "/cal-A1-frames.csv --calibration-frames A2=" + d +
                         "/cal-A2-frames.csv --solve A1=" + d + "/solve-A1.csv --solve A2=" + d +
                         "/solve-A2.csv --fused " + d + "/fused.csv --alignment " + d + "/alignment.csv --snapshot A1=" +
                         SolveDataDir() + "/sea/A1 --sensor A1=config/sensors/a1.yaml --accept-frames 10 --out " + d +
                         "/report.html" + CacheOption());
    m.html = Slurp(d + "/report.html");
    return m;
  }();
  return made;
}

TEST(ReportCli, OneSelfContainedPageWithEverySectionAndTheVerdict) {
  const Made& m = Report();
  ASSERT_EQ(m.run.exit_code, 0) << m.run.err;
  EXPECT_THAT(m.run.err, HasSubstr("checks"));
  for (const char* heading : kHeadings) EXPECT_THAT(m.html, HasSubstr(std::string(">") + heading)) << heading;
  // Nothing is fetched when it is opened: no script, no external reference of any kind.
  EXPECT_THAT(m.html, Not(HasSubstr("<script")));
  EXPECT_THAT(m.html, Not(HasSubstr("src=")));
  EXPECT_THAT(m.html, Not(HasSubstr("href=\"http")));
  EXPECT_THAT(m.html, Not(HasSubstr("url(")));
  EXPECT_THAT(m.html, HasSubstr("href=\"data:image/png;base64,"));  // the star field itself
  // The verdict and its checks, both heads' installation and the fused sigmas.
  EXPECT_THAT(m.html, ::testing::ContainsRegex("ACCEPTED|NOT ACCEPTED"));
  EXPECT_THAT(m.html, HasSubstr("A1 installation azimuth sigma"));
  EXPECT_THAT(m.html, HasSubstr("A2 installation roll sigma"));
  EXPECT_THAT(m.html, HasSubstr("fused heading sigma (median over fused epochs)"));
  EXPECT_THAT(m.html, HasSubstr("head-alignment alarms"));
  // Identified stars labelled with their HIP number and magnitude.
  EXPECT_THAT(m.html, ::testing::ContainsRegex("HIP [0-9]+, V -?[0-9]+\\.[0-9]"));
  // The inputs: software and revision, weather and Earth orientation of the snapshot's session.
  EXPECT_THAT(m.html, HasSubstr("astrodeck 0."));
  EXPECT_THAT(m.html, HasSubstr("A1 weather"));
  EXPECT_THAT(m.html, HasSubstr("A1 Earth orientation"));
}

std::string Chromium() {
  for (const char* path : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(path)) return path;
  }
  return "";
}

// The page as a browser shows it: headless Chromium renders it to a PNG (kept as a test
// artifact) and dumps the DOM it built; no console errors, the headings there, and the
// screenshot is a page with content, not blank.
TEST(ReportCli, HeadlessChromiumRendersItWithTheHeadingsAndNoErrors) {
  const Made& m = Report();
  ASSERT_EQ(m.run.exit_code, 0) << m.run.err;
  const std::string chromium = Chromium();
  ASSERT_FALSE(chromium.empty()) << "chromium not found: install it with bash tools/setup.sh deps (Debian package chromium)";
  const std::string artifacts = std::string(ASTRODECK_TEST_ARTIFACTS);
  fs::create_directories(artifacts);
  const std::string png = artifacts + "/report.png";
  fs::remove(png);
  const std::string flags = " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
                            "--disable-background-networking --user-data-dir=" + m.dir + "/chromium-profile";
  const std::string url = "file://" + fs::absolute(m.dir + "/report.html").string();
  const RunResult shot = RunCommand(chromium + flags + " --window-size=1100,3200 --screenshot=" + png +
                                    " --enable-logging=stderr --v=0 " + url);
  ASSERT_EQ(shot.exit_code, 0) << shot.err;
  EXPECT_THAT(shot.err, Not(HasSubstr("Uncaught")));
  EXPECT_THAT(shot.err, Not(HasSubstr(":CONSOLE(")));  // a console message of the page (none expected)
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << png;
  EXPECT_EQ(image.cols, 1100);
  EXPECT_EQ(image.rows, 3200);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0], 20.0) << "the screenshot is (nearly) blank";
  const RunResult dom = RunCommand(chromium + flags + " --dump-dom " + url);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  for (const char* heading : kHeadings) EXPECT_THAT(dom.out, HasSubstr(heading)) << heading;
  EXPECT_THAT(dom.out, HasSubstr("<svg"));
  std::printf("screenshot: %s\n", png.c_str());
}

TEST(ReportCli, BadInputsAreNamedAndNothingIsWritten) {
  const Made& m = Report();
  const std::string out = m.dir + "/bad.html";
  RunResult run = RunAstrodeck("report --calibration " + m.dir + "/cal-A1.yaml");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--out"));
  // A fused CSV that is not one: the file and the missing column are named.
  run = RunAstrodeck("report --fused " + m.dir + "/solve-A1.csv --out " + out);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("solve-A1.csv:1"));
  EXPECT_THAT(run.err, HasSubstr("missing column sources"));
  // --out naming an input is refused, and the input is untouched.
  const std::string before = Slurp(m.dir + "/fused.csv");
  run = RunAstrodeck("report --fused " + m.dir + "/fused.csv --out " + m.dir + "/fused.csv");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("is also an input"));
  EXPECT_EQ(Slurp(m.dir + "/fused.csv"), before);
  run = RunAstrodeck("report --snapshot A1=" + SolveDataDir() + "/sea/A1 --fused " + m.dir + "/fused.csv --out " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--snapshot A1 needs --sensor A1=FILE"));
  EXPECT_FALSE(fs::exists(out));
}

// The count on the line of `topic` in `astrodeck replay --info` (its last column).
long TopicCount(const std::string& info, const std::string& topic) {
  const std::size_t at = info.find(topic + " ");
  if (at == std::string::npos) return -1;
  const std::size_t end = info.find('\n', at);
  const std::string line = info.substr(at, end - at);
  return std::stol(line.substr(line.find_last_of(' ') + 1));
}

// The number in `html` after `prefix` (e.g. "A1 (... (A1)): " then "100 frames").
long NumberAfter(const std::string& html, const std::string& prefix) {
  const std::size_t at = html.find(prefix);
  if (at == std::string::npos) return -1;
  return std::stol(html.substr(at + prefix.size()));
}

TEST(ReportCli, ARecordingStandsInForTheCsvs) {
  // The recorded live at-sea run (tests/data/recordings): fused, single-head, alignment and
  // calibration topics become the same sections as the CSVs would.
  const Made& m = Report();
  const std::string recording = "tests/data/recordings/at-sea.mcap";
  const std::string out = m.dir + "/recording.html";
  const RunResult run = RunAstrodeck("report --recording " + recording + " --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string html = Slurp(out);
  for (const char* heading : {"Summary", "Ship attitude over time", "Star counts and residuals over time",
                              "Head-alignment monitor", "Inputs"}) {
    EXPECT_THAT(html, HasSubstr(heading)) << heading;
  }
  EXPECT_THAT(html, HasSubstr("recorded InstallationCalibration"));
  // Every recorded frame and attitude is accounted for, against the file's own counts.
  const RunResult info = RunAstrodeck("replay --info " + recording);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const long frames_a1 = NumberAfter(html, "A1 (" + recording + " (A1)): ");
  const long frames_a2 = NumberAfter(html, "A2 (" + recording + " (A2)): ");
  EXPECT_EQ(frames_a1 + frames_a2, TopicCount(info.out, "astrodeck/sensor_attitude"));
  // Ship attitudes: the fused epochs plus one per solved frame of each head.
  const long unsolved_a1 = NumberAfter(html, "A1 (" + recording + " (A1)): " + std::to_string(frames_a1) + " frames, ");
  const long unsolved_a2 = NumberAfter(html, "A2 (" + recording + " (A2)): " + std::to_string(frames_a2) + " frames, ");
  const std::size_t table = html.find("Fused ship attitude (" + recording + ")");
  ASSERT_NE(table, std::string::npos);
  const long epochs = NumberAfter(html.substr(table), "<td>");
  EXPECT_GT(epochs, 50);
  EXPECT_EQ(epochs + (frames_a1 - unsolved_a1) + (frames_a2 - unsolved_a2), TopicCount(info.out, "astrodeck/ship_attitude"));

  // Given with the CSVs it stands in for: refused; a file that is not a recording: named.
  RunResult bad = RunAstrodeck("report --recording " + recording + " --fused " + m.dir + "/fused.csv --out " + out + ".2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--recording and --fused"));
  bad = RunAstrodeck("report --recording " + m.dir + "/fused.csv --out " + out + ".2");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("fused.csv"));
  EXPECT_FALSE(fs::exists(out + ".2"));
}

}  // namespace
