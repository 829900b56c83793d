#include "astrodeck/io/frame_prefetch.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <utility>

namespace astrodeck::io {

FramePrefetcher::FramePrefetcher(const FrameFolder& folder, const ImageShape& shape, int workers, int ahead)
    : folder_(folder),
      shape_(shape),
      ahead_(static_cast<std::size_t>(std::max(ahead, 1))),
      ready_(folder.frames.size()) {
  const int n = std::max(workers, 1);
  workers_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { Work(); });
}

FramePrefetcher::~FramePrefetcher() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

int FramePrefetcher::DefaultWorkers() {
  const unsigned cores = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(cores, 1u, 4u));
}

void FramePrefetcher::Work() {
  for (;;) {
    std::size_t index = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || (next_claim_ < ready_.size() && next_claim_ < taken_ + ahead_); });
      if (stopping_) return;
      index = next_claim_++;
    }
    PrefetchedImage out;
    const auto start = std::chrono::steady_clock::now();
    out.image = LoadFrameImage(folder_, folder_.frames[index], &shape_);
    out.decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ready_[index] = std::move(out);
    }
    changed_.notify_all();
  }
}

PrefetchedImage FramePrefetcher::Take(std::size_t index) {
  std::unique_lock<std::mutex> lock(mutex_);
  assert(index == taken_ && index < ready_.size());  // in order, each once
  changed_.wait(lock, [&] { return ready_[index].has_value(); });
  PrefetchedImage out = std::move(*ready_[index]);
  ready_[index].reset();
  taken_ = index + 1;
  lock.unlock();
  changed_.notify_all();
  return out;
}

}  // namespace astrodeck::io
