#include <fcntl.h>
#include <limits.h>
#include <sys/uio.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <cassert>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>

#include "astrodeck/mcap/mcap.hpp"
#include "records.hpp"

namespace astrodeck::mcap {

using detail::Builder;

const char* CompressionName(Compression compression) { return compression == Compression::kZstd ? "zstd" : ""; }

bool ParseCompression(const std::string& text, Compression* compression) {
  if (text == "none") {
    *compression = Compression::kNone;
  } else if (text == "zstd") {
    *compression = Compression::kZstd;
  } else {
    return false;
  }
  return true;
}

namespace detail {

std::string SchemaContent(std::uint16_t id, const std::string& name, const std::string& encoding,
                          const std::string& data) {
  Builder b;
  b.U16(id);
  b.String(name);
  b.String(encoding);
  b.String(data);  // u32 length + bytes
  return b.bytes();
}

std::string ChannelContent(std::uint16_t id, std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding, const std::map<std::string, std::string>& metadata) {
  Builder b;
  b.U16(id);
  b.U16(schema_id);
  b.String(topic);
  b.String(message_encoding);
  b.StringMap(metadata);
  return b.bytes();
}

}  // namespace detail

namespace {

std::uint32_t Crc(std::uint32_t crc, const void* data, std::size_t size) {
  // zlib's crc32 takes a uInt length: feed large buffers in pieces.
  const auto* p = static_cast<const Bytef*>(data);
  while (size > 0) {
    const std::size_t n = std::min<std::size_t>(size, 1u << 30);
    crc = static_cast<std::uint32_t>(crc32(crc, p, static_cast<uInt>(n)));
    p += n;
    size -= n;
  }
  return crc;
}

std::string Errno(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

}  // namespace

std::unique_ptr<Writer> Writer::Open(const std::string& path, const WriterOptions& options, std::string* error) {
  if (options.chunk_size < 1024 || options.chunk_size > (1u << 30)) {
    *error = "chunk size " + std::to_string(options.chunk_size) + " bytes: allowed 1 KiB to 1 GiB";
    return nullptr;
  }
  if (options.zstd_level < 1 || options.zstd_level > 19) {
    *error = "zstd level " + std::to_string(options.zstd_level) + ": allowed 1 to 19";
    return nullptr;
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    *error = path + " exists: a recording is never overwritten (choose another --out or remove it)";
    return nullptr;
  }
  std::unique_ptr<Writer> writer(new Writer());
  writer->path_ = path;
  writer->part_path_ = path + ".part";
  writer->options_ = options;
  writer->fd_ = ::open(writer->part_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (writer->fd_ < 0) {
    *error = errno == EEXIST ? writer->part_path_ + " exists: an earlier recording that did not close (read it with "
                                                    "`astrodeck replay --info`, then move or remove it)"
                             : Errno("cannot create", writer->part_path_);
    return nullptr;
  }
  Builder header;
  header.String(options.profile);
  header.String(options.library);
  if (!writer->Append(std::string(detail::kMagic, 8) + Builder::Record(detail::kHeader, header.bytes()))) {
    *error = writer->error_;
    return nullptr;
  }
  return writer;
}

Writer::~Writer() {
  if (fd_ >= 0) ::close(fd_);  // not closed: PATH.part stays, readable as a truncated file
}

bool Writer::Append(const std::string& bytes) {
  return AppendPieces({{bytes.data(), bytes.size(), std::nullopt}});
}

bool Writer::AppendPieces(const std::vector<Piece>& pieces) {
  if (!error_.empty()) return false;
  std::vector<iovec> iov;
  std::size_t total = 0;
  for (const Piece& piece : pieces) {
    iov.push_back({const_cast<void*>(piece.data), piece.size});
    total += piece.size;
  }
  std::size_t first = 0;
  while (first < iov.size()) {
    const ssize_t n = ::writev(fd_, iov.data() + first, static_cast<int>(std::min<std::size_t>(iov.size() - first, IOV_MAX)));
    if (n < 0) {
      if (errno == EINTR) continue;
      error_ = Errno("write to", part_path_);
      return false;
    }
    auto left = static_cast<std::size_t>(n);
    while (first < iov.size() && left >= iov[first].iov_len) left -= iov[first++].iov_len;
    if (first < iov.size()) {
      iov[first].iov_base = static_cast<char*>(iov[first].iov_base) + left;
      iov[first].iov_len -= left;
    }
  }
  // The data section's CRC; a piece whose CRC is known is combined, not read again.
  for (const Piece& piece : pieces) {
    data_crc_ = piece.crc ? static_cast<std::uint32_t>(crc32_combine(data_crc_, *piece.crc, static_cast<z_off_t>(piece.size)))
                          : Crc(data_crc_, piece.data, piece.size);
  }
  offset_ += total;
  return true;
}

std::uint16_t Writer::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  assert(!closed_ && schemas_.size() < 65535);
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_.push_back({id, name, encoding, data});
  Append(Builder::Record(detail::kSchema, detail::SchemaContent(id, name, encoding, data)));
  return id;
}

std::uint16_t Writer::AddChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  assert(!closed_ && channels_.size() < 65535);
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  channels_.push_back({id, schema_id, topic, message_encoding, metadata});
  Append(Builder::Record(detail::kChannel, detail::ChannelContent(id, schema_id, topic, message_encoding, metadata)));
  return id;
}

bool Writer::Write(const Message& message) {
  assert(!closed_ && message.channel_id >= 1 && message.channel_id <= channels_.size());
  if (!error_.empty()) return false;
  if (chunk_.empty()) {
    chunk_start_ns_ = message.log_time_ns;
    chunk_end_ns_ = message.log_time_ns;
  }
  chunk_index_[message.channel_id].emplace_back(message.log_time_ns, chunk_.size());
  Builder record;
  record.U8(detail::kMessage);
  record.U64(2 + 4 + 8 + 8 + message.data.size());
  record.U16(message.channel_id);
  record.U32(message.sequence);
  record.U64(message.log_time_ns);
  record.U64(message.publish_time_ns);
  chunk_ += record.bytes();
  chunk_.append(reinterpret_cast<const char*>(message.data.data()), message.data.size());
  chunk_start_ns_ = std::min(chunk_start_ns_, message.log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, message.log_time_ns);

  Statistics& s = statistics_;
  if (s.message_count == 0 || message.log_time_ns < s.message_start_time_ns) s.message_start_time_ns = message.log_time_ns;
  s.message_end_time_ns = std::max(s.message_end_time_ns, message.log_time_ns);
  ++s.message_count;
  ++s.channel_message_counts[message.channel_id];
  return chunk_.size() < options_.chunk_size || FlushChunk();
}

bool Writer::FlushChunk() {
  if (chunk_.empty()) return error_.empty();
  const std::uint32_t uncompressed_crc = Crc(0, chunk_.data(), chunk_.size());
  const char* records = chunk_.data();
  std::size_t records_size = chunk_.size();
  if (options_.compression == Compression::kZstd) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) {
      error_ = std::string("zstd: ") + ZSTD_getErrorName(n);
      return false;
    }
    records = reinterpret_cast<const char*>(compressed_.data());
    records_size = n;
  }
  // The chunk record's head (everything before the records), the records themselves from
  // where they are, and the message indexes: one writev, no copy of the records.
  Builder head;
  const std::string compression = CompressionName(options_.compression);
  const std::uint64_t content_size = 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + records_size;
  head.U8(detail::kChunk);
  head.U64(content_size);
  head.U64(chunk_start_ns_);
  head.U64(chunk_end_ns_);
  head.U64(chunk_.size());
  head.U32(uncompressed_crc);
  head.String(compression);
  head.U64(records_size);
  const std::uint64_t chunk_start = offset_;
  const std::uint64_t chunk_length = detail::kRecordPrefix + content_size;
  Builder offsets;
  std::string indexes;
  for (const auto& [channel_id, entries] : chunk_index_) {
    offsets.U16(channel_id);
    offsets.U64(chunk_start + chunk_length + indexes.size());
    Builder index;
    index.U16(channel_id);
    index.U32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [log_time, offset] : entries) {
      index.U64(log_time);
      index.U64(offset);
    }
    indexes += Builder::Record(detail::kMessageIndex, index.bytes());
  }
  const std::uint64_t index_length = indexes.size();
  std::optional<std::uint32_t> records_crc;
  if (options_.compression == Compression::kNone) records_crc = uncompressed_crc;
  // A kill leaves a chunk whole or cut short; a reader drops a cut one.
  if (!AppendPieces({{head.bytes().data(), head.bytes().size(), std::nullopt},
                     {records, records_size, records_crc},
                     {indexes.data(), indexes.size(), std::nullopt}})) {
    return false;
  }

  Builder chunk_index;
  chunk_index.U64(chunk_start_ns_);
  chunk_index.U64(chunk_end_ns_);
  chunk_index.U64(chunk_start);
  chunk_index.U64(chunk_length);
  chunk_index.U32(static_cast<std::uint32_t>(offsets.bytes().size()));
  chunk_index.Raw(offsets.bytes().data(), offsets.bytes().size());
  chunk_index.U64(index_length);
  chunk_index.String(CompressionName(options_.compression));
  chunk_index.U64(records_size);
  chunk_index.U64(chunk_.size());
  chunk_indexes_ += Builder::Record(detail::kChunkIndex, chunk_index.bytes());
  ++statistics_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  return true;
}

bool Writer::Close() {
  if (closed_) return error_.empty();
  closed_ = true;
  if (!FlushChunk()) return false;
  Builder data_end;
  data_end.U32(data_crc_);
  if (!Append(Builder::Record(detail::kDataEnd, data_end.bytes()))) return false;

  // The summary: one group per record kind, each located by a SummaryOffset.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](std::uint8_t opcode, const std::string& records) {
    if (records.empty()) return;
    groups.emplace_back(opcode, summary_start + summary.size(), records.size());
    summary += records;
  };
  std::string schema_records, channel_records;
  for (const Schema& s : schemas_) {
    schema_records += Builder::Record(detail::kSchema, detail::SchemaContent(s.id, s.name, s.encoding, s.data));
  }
  for (const Channel& c : channels_) {
    channel_records += Builder::Record(
        detail::kChannel, detail::ChannelContent(c.id, c.schema_id, c.topic, c.message_encoding, c.metadata));
  }
  Builder stats;
  const Statistics& s = statistics_;
  stats.U64(s.message_count);
  stats.U16(static_cast<std::uint16_t>(schemas_.size()));
  stats.U32(static_cast<std::uint32_t>(channels_.size()));
  stats.U32(0);  // attachments
  stats.U32(0);  // metadata
  stats.U32(s.chunk_count);
  stats.U64(s.message_start_time_ns);
  stats.U64(s.message_end_time_ns);
  Builder counts;
  for (const auto& [channel_id, count] : s.channel_message_counts) {
    counts.U16(channel_id);
    counts.U64(count);
  }
  stats.U32(static_cast<std::uint32_t>(counts.bytes().size()));
  stats.Raw(counts.bytes().data(), counts.bytes().size());
  group(detail::kSchema, schema_records);
  group(detail::kChannel, channel_records);
  group(detail::kStatistics, Builder::Record(detail::kStatistics, stats.bytes()));
  group(detail::kChunkIndex, chunk_indexes_);

  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [opcode, start, length] : groups) {
    Builder offset;
    offset.U8(opcode);
    offset.U64(start);
    offset.U64(length);
    summary += Builder::Record(detail::kSummaryOffset, offset.bytes());
  }
  // Footer: the summary CRC covers the summary and summary offset sections and the footer up
  // to (not including) the CRC field.
  Builder footer_head;
  footer_head.U8(detail::kFooter);
  footer_head.U64(8 + 8 + 4);
  footer_head.U64(summary_start);
  footer_head.U64(summary_offset_start);
  std::uint32_t summary_crc = Crc(0, summary.data(), summary.size());
  summary_crc = Crc(summary_crc, footer_head.bytes().data(), footer_head.bytes().size());
  Builder footer_crc;
  footer_crc.U32(summary_crc);
  if (!Append(summary + footer_head.bytes() + footer_crc.bytes() + std::string(detail::kMagic, 8))) return false;
  if (::fsync(fd_) != 0) {
    error_ = Errno("fsync", part_path_);
    return false;
  }
  ::close(fd_);
  fd_ = -1;
  // Never over a file that appeared meanwhile: link() fails on an existing target.
  if (::link(part_path_.c_str(), path_.c_str()) != 0) {
    error_ = Errno("cannot rename " + part_path_ + " to", path_) + " (the recording stays as " + part_path_ + ")";
    return false;
  }
  ::unlink(part_path_.c_str());
  return true;
}

}  // namespace astrodeck::mcap
