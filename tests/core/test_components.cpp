// The extractor's run-based component labelling against OpenCV's
// connectedComponentsWithStats (8-connectivity): the same partition of the set pixels, the
// same boxes and areas, labels in the raster order of each component's first pixel, and no
// leftovers when the label image is reused for another mask.
#include <gtest/gtest.h>

#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "components.hpp"

namespace astrodeck::detail {
namespace {

// A mask with about `density` of its pixels set, in blobs (a few per cent, as a star field
// above threshold) or speckle (dense: many components touching diagonally).
cv::Mat RandomMask(int rows, int cols, double density, bool blobs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8U);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (blobs) {
    const int n = static_cast<int>(density * rows * cols / 20.0) + 1;
    for (int i = 0; i < n; ++i) {
      const cv::Point centre(static_cast<int>(u(rng) * cols), static_cast<int>(u(rng) * rows));
      const cv::Size axes(1 + static_cast<int>(u(rng) * 6), 1 + static_cast<int>(u(rng) * 3));
      cv::ellipse(mask, centre, axes, u(rng) * 180.0, 0.0, 360.0, cv::Scalar(255), cv::FILLED);
    }
  } else {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) mask.at<std::uint8_t>(r, c) = u(rng) < density ? 255 : 0;
    }
  }
  return mask;
}

void ExpectSameAsOpenCv(ComponentLabeller& labeller, const cv::Mat& mask, const std::string& what) {
  const std::vector<ComponentBox>& ours = labeller.Label(mask);
  const cv::Mat& labels = labeller.labels();
  cv::Mat cv_labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, cv_labels, stats, centroids, 8, CV_32S);
  ASSERT_EQ(static_cast<int>(ours.size()), n - 1) << what;
  ASSERT_EQ(labels.size(), mask.size()) << what;
  std::map<int, int> to_cv, from_cv;  // our label <-> OpenCV's, pixel by pixel
  int next_first = 1;                 // raster order of first pixels
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      const int mine = labels.at<int>(r, c), theirs = cv_labels.at<int>(r, c);
      ASSERT_EQ(mine == 0, mask.at<std::uint8_t>(r, c) == 0) << what << " at " << c << "," << r;
      if (mine == 0) continue;
      if (to_cv.emplace(mine, theirs).second) {
        EXPECT_EQ(mine, next_first++) << what << ": labels not in raster order";
      }
      ASSERT_EQ(to_cv[mine], theirs) << what << ": our component split at " << c << "," << r;
      from_cv.emplace(theirs, mine);
      ASSERT_EQ(from_cv[theirs], mine) << what << ": two of ours are one of OpenCV's at " << c << "," << r;
    }
  }
  for (const auto& [mine, theirs] : to_cv) {
    const ComponentBox& box = ours[static_cast<std::size_t>(mine - 1)];
    const int* s = stats.ptr<int>(theirs);
    EXPECT_EQ(box.left, s[cv::CC_STAT_LEFT]) << what;
    EXPECT_EQ(box.top, s[cv::CC_STAT_TOP]) << what;
    EXPECT_EQ(box.width, s[cv::CC_STAT_WIDTH]) << what;
    EXPECT_EQ(box.height, s[cv::CC_STAT_HEIGHT]) << what;
    EXPECT_EQ(box.area, s[cv::CC_STAT_AREA]) << what;
  }
}

TEST(ComponentLabeller, MatchesOpenCvOnStarFieldsAndDenseSpeckle) {
  ComponentLabeller labeller;  // one labeller throughout: reuse must leave nothing behind
  std::uint64_t seed = 1;
  for (const cv::Size size : {cv::Size(1024, 256), cv::Size(37, 23), cv::Size(9, 1), cv::Size(1, 40), cv::Size(64, 64)}) {
    for (const double density : {0.0, 0.005, 0.05, 0.3, 0.6}) {
      for (const bool blobs : {true, false}) {
        const std::string what = std::to_string(size.width) + "x" + std::to_string(size.height) + " density " +
                                 std::to_string(density) + (blobs ? " blobs" : " speckle");
        ExpectSameAsOpenCv(labeller, RandomMask(size.height, size.width, density, blobs, seed++), what);
      }
    }
  }
}

// Shapes that join only late: a U (two runs joined at the bottom), a diagonal staircase
// (8-connected only through corners), and a spiral (one component entered many times).
TEST(ComponentLabeller, JoinsUShapesDiagonalsAndSpirals) {
  ComponentLabeller labeller;
  cv::Mat u = cv::Mat::zeros(10, 12, CV_8U);
  cv::rectangle(u, {1, 0}, {2, 8}, cv::Scalar(255), cv::FILLED);
  cv::rectangle(u, {9, 0}, {10, 8}, cv::Scalar(255), cv::FILLED);
  cv::rectangle(u, {1, 8}, {10, 9}, cv::Scalar(255), cv::FILLED);
  ExpectSameAsOpenCv(labeller, u, "U");
  EXPECT_EQ(labeller.Label(u).size(), 1u);

  cv::Mat stairs = cv::Mat::zeros(16, 16, CV_8U);
  for (int i = 0; i < 16; ++i) stairs.at<std::uint8_t>(i, i) = 255;
  for (int i = 0; i < 15; ++i) stairs.at<std::uint8_t>(i, 15 - i) = 255;
  ExpectSameAsOpenCv(labeller, stairs, "stairs");

  cv::Mat spiral = cv::Mat::zeros(41, 41, CV_8U);
  for (int k = 0; k < 10; ++k) {
    cv::rectangle(spiral, {2 * k, 2 * k}, {40 - 2 * k, 40 - 2 * k}, cv::Scalar(255), 1);
    spiral.at<std::uint8_t>(2 * k + 1, 2 * k) = 255;  // a gap and a bridge per ring
    spiral.at<std::uint8_t>(2 * k, 2 * k + 1) = 0;
  }
  ExpectSameAsOpenCv(labeller, spiral, "spiral");
}

}  // namespace
}  // namespace astrodeck::detail
