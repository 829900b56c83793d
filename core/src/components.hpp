// Internal to core (not installed): connected components of the extractor's detection mask.
// The mask is sparse (a few per cent of a star field's pixels are above threshold), so it is
// labelled by runs: each row's runs of set pixels, joined to the touching runs of the row
// above (8-connectivity) by union-find. Only the runs' pixels are written, and the next call
// clears only those, so a frame costs a scan of the mask plus its set pixels, not the whole
// label image twice (OpenCV's connectedComponentsWithStats took ~2.2 ms of a 6.5 ms frame).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace astrodeck::detail {

struct ComponentBox {
  int left = 0, top = 0, width = 0, height = 0;  // bounding box, pixels
  int area = 0;                                  // set pixels
};

// Labels of one mask: label k (1..n) is components[k - 1]. Labels are numbered in the raster
// order of each component's first pixel (row by row, left to right).
class ComponentLabeller {
 public:
  // Labels `mask` (CV_8U, nonzero = set) into `labels()` (CV_32S, 0 = background, the mask's
  // size) and returns the components. The label image is reused between calls.
  const std::vector<ComponentBox>& Label(const cv::Mat& mask);
  const cv::Mat& labels() const { return labels_; }

 private:
  struct Run {
    int row, c0, c1;  // inclusive columns
    int label;        // provisional, then final
  };
  int Find(int label);

  cv::Mat labels_;
  std::vector<Run> runs_;      // this call's runs; the previous call's until it clears them
  std::vector<int> parent_;    // union-find over provisional labels
  std::vector<int> final_;     // provisional root -> final label
  std::vector<ComponentBox> components_;
};

}  // namespace astrodeck::detail
