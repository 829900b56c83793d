// MCAP files (the mcap.dev specification, major version 0): the recording format of
// `astrodeck record` and `astrodeck replay`. Our own writer and reader of the published
// format; no DDS here (schemas, channels and messages are bytes), zstd for chunk compression
// and zlib's crc32 (the CRC-32 the specification names).
//
// WHAT THE WRITER PUTS IN A FILE, in order:
//   magic, Header (profile, library);
//   data section: each Schema and Channel record when it is added (outside chunks, so a
//   truncated file still defines every channel before its first message); Chunks of about
//   `chunk_size` bytes of Message records (compressed as configured, with the CRC-32 of the
//   uncompressed records), each followed by one MessageIndex per channel in it; DataEnd (the
//   CRC-32 of the data section);
//   summary section: every Schema, every Channel, Statistics, every ChunkIndex;
//   summary offset section: one SummaryOffset per group of the summary;
//   Footer (summary start, summary offset start, CRC-32 of the summary), magic.
// All integers little-endian; strings and byte arrays have u32 length prefixes, a chunk's
// records a u64 one.
//
// CRASH SAFETY. The file is written as PATH.part (created with O_EXCL | O_NOFOLLOW, never
// over an existing file) and renamed to PATH by a clean Close(). Chunks reach the file whole
// (one write each), so after kill -9 PATH.part holds every chunk but the one being filled
// (the recorder closes a chunk at chunk_size bytes or after a second, whichever is first):
// Reader reads such a file to its last whole record and says it was truncated.
//
// TIMES are nanoseconds since 1970 (UTC): log_time when the recorder received the message,
// publish_time when its writer published it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace astrodeck::mcap {

enum class Compression { kNone, kZstd };
const char* CompressionName(Compression compression);  // "" (none), "zstd": as in the file
// "none" or "zstd"; false for anything else.
bool ParseCompression(const std::string& text, Compression* compression);

struct Schema {
  std::uint16_t id = 0;  // 0 is reserved (no schema)
  std::string name;      // omgidl: the fully scoped type name, astrodeck::msg::ShipAttitude
  std::string encoding;  // "omgidl"
  std::string data;      // the self-contained IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::vector<std::uint8_t> data;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 1;
  // Message bytes per chunk before it is closed and written; what a kill -9 can lose at most.
  std::size_t chunk_size = 4u << 20;
  std::string profile;  // Header profile; "" for none (ours: no ROS profile applies)
  std::string library = "astrodeck";
};

// Counts of what a writer wrote or a reader read.
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;  // 0 with no message
  std::uint64_t message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

class Writer {
 public:
  // Creates PATH.part; false with *error (naming the path and errno text) when PATH or
  // PATH.part exists, the folder is missing or not writable, or the options are invalid.
  static std::unique_ptr<Writer> Open(const std::string& path, const WriterOptions& options, std::string* error);
  ~Writer();  // without Close(): the file stays as PATH.part, readable like a killed one
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids are assigned in order from 1. False (and *error) after a write error.
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t AddChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata);
  // `message.channel_id` must be an added channel (programmer error otherwise).
  bool Write(const Message& message);
  // Closes the open chunk now (its messages reach the file: a recorder calls it every second
  // so a kill -9 loses at most that much of a slow stream).
  bool Flush() { return FlushChunk(); }
  bool has_open_chunk() const { return !chunk_.empty(); }
  // Closes the last chunk, writes the summary and footer, fsyncs and renames PATH.part to PATH.
  bool Close();

  const Statistics& statistics() const { return statistics_; }
  std::uint64_t bytes_written() const { return offset_; }
  const std::string& error() const { return error_; }
  const std::string& path() const { return path_; }

 private:
  Writer() = default;
  struct Piece {
    const void* data;
    std::size_t size;
    std::optional<std::uint32_t> crc;  // its CRC-32 when already known
  };
  bool FlushChunk();
  bool Append(const std::string& bytes);
  bool AppendPieces(const std::vector<Piece>& pieces);

  std::string path_;
  std::string part_path_;
  WriterOptions options_;
  int fd_ = -1;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::string error_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  Statistics statistics_;
  // The open chunk: its uncompressed records and, per channel, (log time, offset in them).
  std::string chunk_;
  std::uint64_t chunk_start_ns_ = 0;
  std::uint64_t chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::string chunk_indexes_;  // the ChunkIndex records for the summary
  std::vector<std::uint8_t> compressed_;
};

// What a reader found: the definitions, the counts, and every problem (a CRC that does not
// match, a truncated file, a summary that disagrees with the data).
struct FileInfo {
  std::string profile;
  std::string library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  Statistics counted;                   // from the data section, as read
  std::optional<Statistics> summary;    // the file's Statistics record, when it has a summary
  bool truncated = false;               // no footer: a killed writer's file, read to its last whole record
  std::uint64_t readable_bytes = 0;     // bytes up to the last whole record
  std::uint32_t chunks_checked = 0;     // chunk CRCs verified
  std::vector<std::string> problems;    // empty: the file is sound
};

// Reads a file record by record, chunk by chunk (never the whole file into memory).
class Reader {
 public:
  // False with *error when the file cannot be opened or does not start with the magic.
  static std::unique_ptr<Reader> Open(const std::string& path, std::string* error);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Calls on_message for every message in file order (for our files, the order received);
  // stops early when it returns false. Chunk CRCs are checked as they are read: a chunk that
  // fails is skipped and recorded in info().problems. Returns false only on a read error or a
  // malformed file (the reason in *error); a truncated file reads to its last whole record.
  bool ReadAll(const std::function<bool(const Channel&, const Message&)>& on_message, std::string* error);
  // Reads only the summary at the file's end (schemas, channels, statistics), for a replay
  // that sets up its writers before the first message. False when the file has none (a
  // killed writer's file): ReadAll still reads it. Call before ReadAll.
  bool ReadSummary();
  // After ReadAll: what was found (definitions, counts, problems).
  const FileInfo& info() const { return info_; }

 private:
  Reader() = default;
  bool ReadRecords(const std::uint8_t* data, std::size_t size, bool in_chunk,
                   const std::function<bool(const Channel&, const Message&)>& on_message, bool* stop,
                   std::string* error);
  void ReadSummarySection(bool after_data);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  FileInfo info_;
  std::uint32_t data_crc_ = 0;
};

}  // namespace astrodeck::mcap
