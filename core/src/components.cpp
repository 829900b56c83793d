#include "components.hpp"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>

namespace astrodeck::detail {

int ComponentLabeller::Find(int label) {
  while (parent_[static_cast<std::size_t>(label)] != label) {
    int& up = parent_[static_cast<std::size_t>(label)];
    up = parent_[static_cast<std::size_t>(up)];  // path halving
    label = up;
  }
  return label;
}

const std::vector<ComponentBox>& ComponentLabeller::Label(const cv::Mat& mask) {
  assert(mask.type() == CV_8UC1);
  // Clear what the last call wrote, or start from a zeroed image of the new size.
  if (labels_.rows == mask.rows && labels_.cols == mask.cols && labels_.type() == CV_32S) {
    for (const Run& run : runs_) {
      std::fill(labels_.ptr<int>(run.row) + run.c0, labels_.ptr<int>(run.row) + run.c1 + 1, 0);
    }
  } else {
    labels_.create(mask.rows, mask.cols, CV_32S);
    labels_.setTo(0);
  }
  runs_.clear();
  parent_.assign(1, 0);  // provisional labels from 1
  components_.clear();

  // Runs, row by row, each joined to the runs of the row above that touch it (8-connected:
  // columns overlapping or diagonal neighbours).
  std::size_t above_begin = 0, above_end = 0;
  const int width = mask.cols;
  for (int r = 0; r < mask.rows; ++r) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(r);
    const std::size_t row_begin = runs_.size();
    std::size_t above = above_begin;
    int c = 0;
    while (c < width) {
      if (c + 8 <= width) {  // skip empty 8-pixel blocks: most of the mask
        std::uint64_t block = 0;
        std::memcpy(&block, row + c, sizeof block);
        if (block == 0) {
          c += 8;
          continue;
        }
      }
      if (row[c] == 0) {
        ++c;
        continue;
      }
      const int c0 = c;
      while (c < width && row[c] != 0) ++c;
      Run run{r, c0, c - 1, 0};
      // Runs above that end left of this one's left neighbour cannot touch it or later ones.
      while (above < above_end && runs_[above].c1 < run.c0 - 1) ++above;
      for (std::size_t a = above; a < above_end && runs_[a].c0 <= run.c1 + 1; ++a) {
        const int root = Find(runs_[a].label);
        if (run.label == 0) {
          run.label = root;
        } else if (root != Find(run.label)) {
          // Union: the smaller provisional label becomes the root, so a component's root is
          // its first run's label.
          const int mine = Find(run.label);
          parent_[static_cast<std::size_t>(std::max(root, mine))] = std::min(root, mine);
        }
      }
      if (run.label == 0) {
        run.label = static_cast<int>(parent_.size());
        parent_.push_back(run.label);
      }
      runs_.push_back(run);
    }
    above_begin = row_begin;
    above_end = runs_.size();
  }

  // Final labels in the raster order of each component's first run, boxes and areas, and
  // the label image.
  final_.assign(parent_.size(), 0);
  for (Run& run : runs_) {
    const int root = Find(run.label);
    int& label = final_[static_cast<std::size_t>(root)];
    if (label == 0) {
      components_.push_back({run.c0, run.row, 0, 0, 0});
      label = static_cast<int>(components_.size());
    }
    run.label = label;
    ComponentBox& box = components_[static_cast<std::size_t>(label - 1)];
    const int right = std::max(box.left + box.width - 1, run.c1);
    box.left = std::min(box.left, run.c0);
    box.width = right - box.left + 1;
    box.height = run.row - box.top + 1;
    box.area += run.c1 - run.c0 + 1;
    std::fill(labels_.ptr<int>(run.row) + run.c0, labels_.ptr<int>(run.row) + run.c1 + 1, label);
  }
  return components_;
}

}  // namespace astrodeck::detail
