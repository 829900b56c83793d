// The MCAP writer's throughput (services/mcap) on raw-image-sized messages: rendered
// 1024 x 1024 16-bit frames (bench_frames.hpp, 30 stars and the full noise model, 2 MiB
// each), written to a file on this machine's disk, without compression and with zstd level 1.
// Target (issue 13): 200 MB/s or more without compression, the recorder's share of two heads at
// 10 Hz being 40 MB/s. Bytes per second count message payloads; the file is fsynced at Close().
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "astrodeck/core/render.hpp"
#include "astrodeck/mcap/mcap.hpp"
#include "bench_frames.hpp"

namespace astrodeck {
namespace {

// Eight different noisy frames, as bytes.
const std::vector<std::vector<std::uint8_t>>& Frames() {
  static const std::vector<std::vector<std::uint8_t>> frames = [] {
    std::vector<std::vector<std::uint8_t>> out;
    const ImagingConfig config;
    for (int k = 0; k < 8; ++k) {
      std::mt19937_64 rng(static_cast<std::uint64_t>(k + 1));
      const RenderedFrame frame = RenderFrame(bench::ThirtyStarFrame(config, k % 2 == 1, 2), config, rng);
      const auto* p = frame.image.ptr<std::uint8_t>();
      out.emplace_back(p, p + frame.image.total() * frame.image.elemSize());
    }
    return out;
  }();
  return frames;
}

void WriteFrames(benchmark::State& state, mcap::Compression compression) {
  const auto& frames = Frames();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("astrodeck_bench_mcap_" + std::to_string(::getpid()) + ".mcap"))
                               .string();
  std::uint64_t payload = 0, file_bytes = 0;
  for (auto _ : state) {
    std::filesystem::remove(path);
    mcap::WriterOptions options;
    options.compression = compression;
    std::string error;
    std::unique_ptr<mcap::Writer> writer = mcap::Writer::Open(path, options, &error);
    if (writer == nullptr) {
      state.SkipWithError(error.c_str());
      return;
    }
    const std::uint16_t schema = writer->AddSchema("astrodeck::msg::RawImage", "omgidl", "struct RawImage {};");
    const std::uint16_t channel = writer->AddChannel(schema, "astrodeck/raw_image", "cdr", {});
    mcap::Message message;
    message.channel_id = channel;
    for (int k = 0; k < 64; ++k) {  // 128 MiB
      message.sequence = static_cast<std::uint32_t>(k);
      message.log_time_ns = message.publish_time_ns = 1'700'000'000'000'000'000ull + static_cast<std::uint64_t>(k) * 50'000'000ull;
      message.data = frames[static_cast<std::size_t>(k) % frames.size()];
      writer->Write(message);
      payload += message.data.size();
    }
    if (!writer->Close()) state.SkipWithError(writer->error().c_str());
    file_bytes += writer->bytes_written();
  }
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<std::int64_t>(payload));
  state.counters["file_over_payload"] = static_cast<double>(file_bytes) / static_cast<double>(payload);
}

void BM_McapWriteRawImagesUncompressed(benchmark::State& state) { WriteFrames(state, mcap::Compression::kNone); }
BENCHMARK(BM_McapWriteRawImagesUncompressed)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_McapWriteRawImagesZstd1(benchmark::State& state) { WriteFrames(state, mcap::Compression::kZstd); }
BENCHMARK(BM_McapWriteRawImagesZstd1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace astrodeck
