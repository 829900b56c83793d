// Decoding a folder's images ahead of the solver. PNG decoding (zlib inflate, ~11 ms per
// 1024 x 1024 16-bit frame here) costs more than solving a tracked frame (1-5 ms), so
// `solve`, `calibrate`, `fuse` and `report` decode in worker threads while the pipeline runs the frames
// strictly in order: results are identical to a sequential run, only sooner.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "astrodeck/io/frame_folder.hpp"

namespace astrodeck::io {

struct PrefetchedImage {
  FrameImage image;        // as LoadFrameImage returns it (ok, or the reason it did not load)
  double decode_ms = 0.0;  // the decode's own wall time, in its worker
};

class FramePrefetcher {
 public:
  // Decodes folder.frames[0..] in `workers` threads (at least 1), at most `ahead` frames
  // ahead of the one last taken (bounded memory: ahead x one image). The folder must outlive
  // the prefetcher.
  FramePrefetcher(const FrameFolder& folder, const ImageShape& shape, int workers, int ahead);
  ~FramePrefetcher();  // stops the workers; frames not yet taken are dropped
  FramePrefetcher(const FramePrefetcher&) = delete;
  FramePrefetcher& operator=(const FramePrefetcher&) = delete;

  // Frame `index`, waiting for its decode. Frames must be taken in order, each once.
  PrefetchedImage Take(std::size_t index);

  // Workers for this machine: one per core, at most 4 (the solver's thread mostly waits).
  static int DefaultWorkers();

 private:
  void Work();

  const FrameFolder& folder_;
  const ImageShape shape_;
  const std::size_t ahead_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::optional<PrefetchedImage>> ready_;  // by frame index
  std::size_t next_claim_ = 0;                         // the next frame a worker decodes
  std::size_t taken_ = 0;                              // frames taken so far
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace astrodeck::io
