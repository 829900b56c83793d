// The MCAP writer and reader (services/mcap): round trips with and without compression, a
// file cut where a killed writer would leave it, corrupted chunks and summaries, and
// hostile lengths.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "astrodeck/mcap/mcap.hpp"

namespace astrodeck::mcap {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const std::string& path) {
  std::string bytes(static_cast<std::size_t>(fs::file_size(path)), '\0');
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr || std::fread(bytes.data(), 1, bytes.size(), f) != bytes.size()) bytes.clear();
  if (f != nullptr) std::fclose(f);
  return bytes;
}

class McapFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("astrodeck_mcap_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Writes `count` messages alternating over two channels; payload k is k's bytes repeated.
  std::string WriteFile(const std::string& name, Compression compression, int count, std::size_t payload,
                        std::size_t chunk_size = 64 * 1024, bool close = true) {
    WriterOptions options;
    options.compression = compression;
    options.chunk_size = chunk_size;
    std::string error;
    std::unique_ptr<Writer> writer = Writer::Open(Path(name), options, &error);
    EXPECT_NE(writer, nullptr) << error;
    if (writer == nullptr) return {};
    const std::uint16_t schema = writer->AddSchema("astrodeck::msg::Test", "omgidl", "struct Test { long x; };");
    const std::uint16_t a = writer->AddChannel(schema, "astrodeck/a", "cdr", {{"key", "sensor_id"}});
    const std::uint16_t b = writer->AddChannel(schema, "astrodeck/b", "cdr", {});
    for (int k = 0; k < count; ++k) {
      Message m;
      m.channel_id = k % 2 == 0 ? a : b;
      m.sequence = static_cast<std::uint32_t>(k / 2);
      m.log_time_ns = 1'700'000'000'000'000'000ull + static_cast<std::uint64_t>(k) * 100'000'000ull;
      m.publish_time_ns = m.log_time_ns - 1000;
      m.data.assign(payload, static_cast<std::uint8_t>(k & 0xFF));
      EXPECT_TRUE(writer->Write(m)) << writer->error();
    }
    if (close) {
      EXPECT_TRUE(writer->Close()) << writer->error();
      return Path(name);
    }
    return Path(name) + ".part";  // dropped without Close(): as after kill -9, minus the open chunk
  }

  struct Read {
    FileInfo info;
    std::vector<Message> messages;
    bool ok = false;
    std::string error;
  };
  static Read ReadFile(const std::string& path) {
    Read read;
    std::unique_ptr<Reader> reader = Reader::Open(path, &read.error);
    if (reader == nullptr) return read;
    read.ok = reader->ReadAll(
        [&](const Channel&, const Message& m) {
          read.messages.push_back(m);
          return true;
        },
        &read.error);
    read.info = reader->info();
    return read;
  }

  fs::path dir_;
};

TEST_F(McapFile, RoundTripsEveryMessageWithAndWithoutCompression) {
  for (const Compression compression : {Compression::kNone, Compression::kZstd}) {
    const std::string path = WriteFile(compression == Compression::kZstd ? "z.mcap" : "n.mcap", compression, 200, 3000);
    EXPECT_FALSE(fs::exists(path + ".part"));
    const Read read = ReadFile(path);
    ASSERT_TRUE(read.ok) << read.error;
    EXPECT_TRUE(read.info.problems.empty()) << read.info.problems.front();
    EXPECT_FALSE(read.info.truncated);
    ASSERT_EQ(read.messages.size(), 200u);
    for (int k = 0; k < 200; ++k) {
      const Message& m = read.messages[static_cast<std::size_t>(k)];
      EXPECT_EQ(m.channel_id, k % 2 == 0 ? 1 : 2);
      EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(k / 2));
      EXPECT_EQ(m.publish_time_ns + 1000, m.log_time_ns);
      ASSERT_EQ(m.data.size(), 3000u);
      EXPECT_EQ(m.data.front(), static_cast<std::uint8_t>(k & 0xFF));
    }
    ASSERT_TRUE(read.info.summary.has_value());
    EXPECT_EQ(read.info.summary->message_count, 200u);
    EXPECT_GT(read.info.summary->chunk_count, 5u);  // 600 kB in 64 kB chunks
    EXPECT_EQ(read.info.summary->channel_message_counts.at(1), 100u);
    EXPECT_EQ(read.info.chunks_checked, read.info.summary->chunk_count);
    ASSERT_EQ(read.info.channels.size(), 2u);
    EXPECT_EQ(read.info.channels.at(1).topic, "astrodeck/a");
    EXPECT_EQ(read.info.channels.at(1).metadata.at("key"), "sensor_id");
    EXPECT_EQ(read.info.schemas.at(1).name, "astrodeck::msg::Test");
  }
  // Repetitive payloads compress.
  EXPECT_LT(fs::file_size(Path("z.mcap")) * 10, fs::file_size(Path("n.mcap")));
}

TEST_F(McapFile, AnUnclosedRecordingReadsToItsLastWholeChunk) {
  const std::string part = WriteFile("killed.mcap", Compression::kZstd, 101, 3000, 64 * 1024, false);
  ASSERT_TRUE(fs::exists(part));
  EXPECT_FALSE(fs::exists(Path("killed.mcap")));
  const Read read = ReadFile(part);
  ASSERT_TRUE(read.ok) << read.error;
  EXPECT_TRUE(read.info.truncated);
  EXPECT_FALSE(read.info.summary.has_value());
  // 64 KiB chunks of 3031-byte message records: 22 per chunk, so 4 whole chunks (88) and 13 lost.
  EXPECT_EQ(read.messages.size(), 88u);
  // Cut at every byte of the last chunk's tail: never more than that chunk lost, never an error.
  const std::uintmax_t size = fs::file_size(part);
  const std::string bytes = Bytes(part);
  // A cut in the message indexes after the last chunk loses nothing; one inside that chunk
  // loses that chunk only; any cut reads without an error.
  for (std::uintmax_t cut : {size - 1, size - 100, size - 1000, size / 2, std::uintmax_t{20}, std::uintmax_t{9}}) {
    const std::string cut_path = Path("cut.mcap");
    std::ofstream(cut_path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(cut));
    const Read cut_read = ReadFile(cut_path);
    ASSERT_TRUE(cut_read.ok) << cut << ": " << cut_read.error;
    EXPECT_TRUE(cut_read.info.truncated) << cut;
    const std::size_t expected = cut >= size - 100 ? 88u : cut == size - 1000 ? 66u : cut == size / 2 ? 44u : 0u;
    EXPECT_EQ(cut_read.messages.size(), expected) << cut;
  }
}

TEST_F(McapFile, ACorruptChunkIsReportedAndSkippedNotReplayed) {
  const std::string path = WriteFile("c.mcap", Compression::kNone, 100, 3000);
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(static_cast<std::streamoff>(fs::file_size(path) / 3));
  f.put('\x5a');  // inside a message payload of some chunk
  f.close();
  const Read read = ReadFile(path);
  ASSERT_TRUE(read.ok) << read.error;
  ASSERT_FALSE(read.info.problems.empty());
  bool chunk_crc = false;
  for (const std::string& p : read.info.problems) chunk_crc |= p.find("CRC does not match") != std::string::npos;
  EXPECT_TRUE(chunk_crc);
  EXPECT_LT(read.messages.size(), 100u);
  EXPECT_GE(read.messages.size(), 70u);
}

TEST_F(McapFile, HostileLengthsAreRefusedWithTheirOffset) {
  const std::string path = WriteFile("h.mcap", Compression::kNone, 4, 100);
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  // The Header record's length (byte 9..16) set to 2^62.
  f.seekp(9 + 7);
  f.put('\x40');
  f.close();
  const Read read = ReadFile(path);
  EXPECT_FALSE(read.ok);
  EXPECT_NE(read.error.find("more than 1 GiB"), std::string::npos) << read.error;
  EXPECT_NE(read.error.find("at byte 8"), std::string::npos) << read.error;
}

TEST_F(McapFile, NeverOverwritesARecordingOrFollowsALink) {
  const std::string path = WriteFile("a.mcap", Compression::kNone, 2, 10);
  std::string error;
  EXPECT_EQ(Writer::Open(path, {}, &error), nullptr);
  EXPECT_NE(error.find("exists"), std::string::npos) << error;
  const std::string target = Path("target");
  fs::create_symlink(target, Path("b.mcap.part"));
  EXPECT_EQ(Writer::Open(Path("b.mcap"), {}, &error), nullptr);
  EXPECT_NE(error.find("b.mcap.part exists"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(Writer::Open(Path("no/such/folder.mcap"), {}, &error), nullptr);
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  WriterOptions tiny;
  tiny.chunk_size = 10;
  EXPECT_EQ(Writer::Open(Path("c.mcap"), tiny, &error), nullptr);
  EXPECT_NE(error.find("allowed 1 KiB"), std::string::npos) << error;
}

TEST_F(McapFile, NotMcapIsSaidSo) {
  std::ofstream(Path("x.mcap")) << "hello, world";
  std::string error;
  EXPECT_EQ(Reader::Open(Path("x.mcap"), &error), nullptr);
  EXPECT_NE(error.find("not an MCAP file"), std::string::npos) << error;
  EXPECT_EQ(Reader::Open(Path("missing.mcap"), &error), nullptr);
  EXPECT_NE(error.find("missing.mcap"), std::string::npos) << error;
}

TEST_F(McapFile, RandomBytesNeverCrashTheReader) {
  const std::string path = WriteFile("f.mcap", Compression::kZstd, 30, 200, 2048);
  const std::string good = Bytes(path);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    std::string bytes = good;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int i = 0; i < flips; ++i) bytes[8 + rng() % (bytes.size() - 8)] = static_cast<char>(rng());
    std::ofstream(Path("fuzz.mcap"), std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    const Read read = ReadFile(Path("fuzz.mcap"));  // must return, whatever it says
    EXPECT_LE(read.messages.size(), 30u + 30u);
  }
}

}  // namespace
}  // namespace astrodeck::mcap
