#include <zlib.h>
#include <zstd.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "astrodeck/mcap/mcap.hpp"
#include "records.hpp"

namespace astrodeck::mcap {

using detail::Parser;

namespace {

// Larger records are refused as malformed rather than allocated (a hostile length field).
constexpr std::uint64_t kMaxRecordBytes = 1ull << 30;

std::uint32_t Crc(std::uint32_t crc, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    const std::size_t n = std::min<std::size_t>(size, 1u << 30);
    crc = static_cast<std::uint32_t>(crc32(crc, data, static_cast<uInt>(n)));
    data += n;
    size -= n;
  }
  return crc;
}

std::string At(std::uint64_t offset) { return " at byte " + std::to_string(offset); }

Statistics ParseStatistics(Parser* p) {
  Statistics s;
  s.message_count = p->U64();
  p->U16();  // schema count
  p->U32();  // channel count
  p->U32();  // attachments
  p->U32();  // metadata
  s.chunk_count = p->U32();
  s.message_start_time_ns = p->U64();
  s.message_end_time_ns = p->U64();
  const std::uint32_t n = p->U32();
  const std::uint8_t* counts = p->Bytes(n);
  if (counts == nullptr) return s;
  Parser c(counts, n);
  while (c.ok() && c.remaining() >= 10) {
    const std::uint16_t id = c.U16();
    s.channel_message_counts[id] = c.U64();
  }
  return s;
}

}  // namespace

std::unique_ptr<Reader> Reader::Open(const std::string& path, std::string* error) {
  std::unique_ptr<Reader> reader(new Reader());
  reader->path_ = path;
  reader->file_ = std::fopen(path.c_str(), "rb");
  if (reader->file_ == nullptr) {
    *error = "cannot open " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  std::fseek(reader->file_, 0, SEEK_END);
  reader->file_size_ = static_cast<std::uint64_t>(std::ftell(reader->file_));
  std::fseek(reader->file_, 0, SEEK_SET);
  char magic[8] = {};
  if (std::fread(magic, 1, 8, reader->file_) != 8 || std::memcmp(magic, detail::kMagic, 8) != 0) {
    *error = path + " is not an MCAP file (no MCAP magic at its start)";
    return nullptr;
  }
  reader->data_crc_ = Crc(0, reinterpret_cast<const std::uint8_t*>(magic), 8);
  return reader;
}

Reader::~Reader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool Reader::ReadRecords(const std::uint8_t* data, std::size_t size, bool in_chunk,
                         const std::function<bool(const Channel&, const Message&)>& on_message, bool* stop,
                         std::string* error) {
  Parser records(data, size);
  while (records.remaining() > 0 && !*stop) {
    const std::uint8_t opcode = records.U8();
    const std::uint64_t length = records.U64();
    const std::uint8_t* content = records.Bytes(length);
    if (content == nullptr) {
      *error = path_ + ": a record inside a chunk runs past the chunk's end";
      return false;
    }
    Parser p(content, static_cast<std::size_t>(length));
    if (opcode == detail::kSchema) {
      Schema s;
      s.id = p.U16();
      s.name = p.String();
      s.encoding = p.String();
      s.data = p.String();
      if (p.ok()) info_.schemas[s.id] = s;
    } else if (opcode == detail::kChannel) {
      Channel c;
      c.id = p.U16();
      c.schema_id = p.U16();
      c.topic = p.String();
      c.message_encoding = p.String();
      c.metadata = p.StringMap();
      if (p.ok()) info_.channels[c.id] = c;
    } else if (opcode == detail::kMessage) {
      Message m;
      m.channel_id = p.U16();
      m.sequence = p.U32();
      m.log_time_ns = p.U64();
      m.publish_time_ns = p.U64();
      if (!p.ok()) {
        *error = path_ + ": a message record is shorter than its header";
        return false;
      }
      const std::uint8_t* body = p.Bytes(p.remaining());
      m.data.assign(body, body + (length - 22));
      const auto channel = info_.channels.find(m.channel_id);
      if (channel == info_.channels.end()) {
        info_.problems.push_back("a message on channel " + std::to_string(m.channel_id) +
                                 ", which no channel record defines before it");
        continue;
      }
      Statistics& s = info_.counted;
      if (s.message_count == 0 || m.log_time_ns < s.message_start_time_ns) s.message_start_time_ns = m.log_time_ns;
      s.message_end_time_ns = std::max(s.message_end_time_ns, m.log_time_ns);
      ++s.message_count;
      ++s.channel_message_counts[m.channel_id];
      if (!on_message(channel->second, m)) *stop = true;
    } else if (in_chunk) {
      info_.problems.push_back("record opcode " + std::to_string(opcode) + " inside a chunk (ignored)");
    }
    if (!p.ok()) {
      *error = path_ + ": record opcode " + std::to_string(opcode) + " is malformed";
      return false;
    }
  }
  return true;
}

bool Reader::ReadAll(const std::function<bool(const Channel&, const Message&)>& on_message, std::string* error) {
  std::vector<std::uint8_t> content, records;
  std::uint64_t offset = 8;
  bool stop = false, data_end = false;
  while (!stop) {
    std::uint8_t prefix[detail::kRecordPrefix];
    if (offset + detail::kRecordPrefix > file_size_ ||
        std::fread(prefix, 1, detail::kRecordPrefix, file_) != detail::kRecordPrefix) {
      info_.truncated = true;
      break;
    }
    const std::uint8_t opcode = prefix[0];
    Parser prefix_parser(prefix + 1, 8);
    const std::uint64_t length = prefix_parser.U64();
    if (length > kMaxRecordBytes) {
      *error = path_ + ": record opcode " + std::to_string(opcode) + " claims " + std::to_string(length) +
               " bytes (more than 1 GiB)" + At(offset);
      return false;
    }
    if (offset + detail::kRecordPrefix + length > file_size_) {
      info_.truncated = true;  // the record a killed writer was writing
      break;
    }
    content.resize(static_cast<std::size_t>(length));
    if (length > 0 && std::fread(content.data(), 1, content.size(), file_) != content.size()) {
      *error = path_ + ": read error" + At(offset);
      return false;
    }
    if (opcode == detail::kDataEnd) {
      Parser p(content.data(), content.size());
      const std::uint32_t crc = p.U32();
      if (crc != 0 && crc != data_crc_) info_.problems.push_back("the data section's CRC does not match");
      data_end = true;
      info_.readable_bytes = offset + detail::kRecordPrefix + length;
      break;
    }
    data_crc_ = Crc(data_crc_, prefix, sizeof prefix);
    data_crc_ = Crc(data_crc_, content.data(), content.size());
    if (opcode == detail::kHeader) {
      Parser p(content.data(), content.size());
      info_.profile = p.String();
      info_.library = p.String();
    } else if (opcode == detail::kChunk) {
      Parser p(content.data(), content.size());
      p.U64();
      p.U64();
      const std::uint64_t uncompressed_size = p.U64();
      const std::uint32_t uncompressed_crc = p.U32();
      const std::string compression = p.String();
      const std::uint64_t records_size = p.U64();
      const std::uint8_t* data = p.Bytes(records_size);
      if (!p.ok() || uncompressed_size > kMaxRecordBytes) {
        *error = path_ + ": malformed chunk" + At(offset);
        return false;
      }
      const std::uint8_t* plain = data;
      if (compression == "zstd") {
        records.resize(static_cast<std::size_t>(uncompressed_size));
        const std::size_t n = ZSTD_decompress(records.data(), records.size(), data, records_size);
        if (ZSTD_isError(n) || n != uncompressed_size) {
          info_.problems.push_back("chunk" + At(offset) + " does not decompress (zstd)");
          offset += detail::kRecordPrefix + length;
          continue;
        }
        plain = records.data();
      } else if (!compression.empty()) {
        info_.problems.push_back("chunk" + At(offset) + ": compression '" + compression + "' is not supported");
        offset += detail::kRecordPrefix + length;
        continue;
      } else if (records_size != uncompressed_size) {
        *error = path_ + ": uncompressed chunk" + At(offset) + " with two sizes";
        return false;
      }
      if (uncompressed_crc != 0 && Crc(0, plain, uncompressed_size) != uncompressed_crc) {
        info_.problems.push_back("chunk" + At(offset) + ": CRC does not match (its messages skipped)");
        offset += detail::kRecordPrefix + length;
        continue;
      }
      ++info_.chunks_checked;
      ++info_.counted.chunk_count;
      if (!ReadRecords(plain, static_cast<std::size_t>(uncompressed_size), true, on_message, &stop, error)) return false;
    } else if (opcode == detail::kSchema || opcode == detail::kChannel || opcode == detail::kMessage) {
      std::vector<std::uint8_t> whole(prefix, prefix + sizeof prefix);
      whole.insert(whole.end(), content.begin(), content.end());
      if (!ReadRecords(whole.data(), whole.size(), false, on_message, &stop, error)) return false;
    } else if (opcode == detail::kFooter) {
      break;  // no DataEnd (allowed): no summary to check either
    }
    // Message indexes, attachments, metadata: nothing a replay needs.
    offset += detail::kRecordPrefix + length;
    info_.readable_bytes = offset;
  }
  if (!data_end && !stop && !info_.truncated) info_.readable_bytes = offset;
  if (data_end && !stop) {
    ReadSummarySection(true);
    if (info_.summary) {
      const Statistics& s = *info_.summary;
      const Statistics& c = info_.counted;
      if (s.message_count != c.message_count || s.chunk_count != c.chunk_count ||
          s.channel_message_counts != c.channel_message_counts) {
        info_.problems.push_back("the summary's statistics (" + std::to_string(s.message_count) + " messages, " +
                                 std::to_string(s.chunk_count) + " chunks) disagree with the data (" +
                                 std::to_string(c.message_count) + ", " + std::to_string(c.chunk_count) + ")");
      }
    }
  }
  return true;
}

bool Reader::ReadSummary() {
  const std::size_t problems = info_.problems.size();
  ReadSummarySection(false);
  const bool found = info_.summary.has_value() && info_.problems.size() == problems;
  info_.problems.resize(problems);  // ReadAll reports them
  info_.truncated = false;
  std::fseek(file_, 8, SEEK_SET);
  return found;
}

void Reader::ReadSummarySection(bool after_data) {
  constexpr std::size_t kFooterBytes = detail::kRecordPrefix + 20 + 8;
  if (file_size_ < kFooterBytes + 8) {
    info_.truncated = true;
    return;
  }
  std::vector<std::uint8_t> tail(kFooterBytes);
  std::fseek(file_, static_cast<long>(file_size_ - kFooterBytes), SEEK_SET);
  if (std::fread(tail.data(), 1, tail.size(), file_) != tail.size() || tail[0] != detail::kFooter ||
      std::memcmp(tail.data() + kFooterBytes - 8, detail::kMagic, 8) != 0) {
    info_.truncated = true;  // the summary was being written when the writer died
    return;
  }
  Parser footer(tail.data() + detail::kRecordPrefix, 20);
  const std::uint64_t summary_start = footer.U64();
  footer.U64();  // summary offset start
  const std::uint32_t summary_crc = footer.U32();
  if (summary_start == 0) return;  // no summary
  const std::uint64_t footer_start = file_size_ - kFooterBytes;
  if (summary_start < (after_data ? info_.readable_bytes : 8) || summary_start > footer_start) {
    info_.problems.push_back("the footer's summary start" + At(summary_start) + " is outside the file");
    return;
  }
  std::vector<std::uint8_t> summary(static_cast<std::size_t>(footer_start - summary_start));
  std::fseek(file_, static_cast<long>(summary_start), SEEK_SET);
  if (std::fread(summary.data(), 1, summary.size(), file_) != summary.size()) {
    info_.problems.push_back("the summary cannot be read");
    return;
  }
  if (summary_crc != 0) {
    std::uint32_t crc = Crc(0, summary.data(), summary.size());
    crc = Crc(crc, tail.data(), detail::kRecordPrefix + 16);
    if (crc != summary_crc) info_.problems.push_back("the summary's CRC does not match");
  }
  Parser records(summary.data(), summary.size());
  while (records.ok() && records.remaining() > 0) {
    const std::uint8_t opcode = records.U8();
    const std::uint64_t length = records.U64();
    const std::uint8_t* content = records.Bytes(length);
    if (content == nullptr) break;
    if (opcode == detail::kStatistics) {
      Parser p(content, static_cast<std::size_t>(length));
      info_.summary = ParseStatistics(&p);
    } else if (opcode == detail::kSchema || opcode == detail::kChannel) {
      // The definitions, as in the data section (a message-less parse of the record).
      std::vector<std::uint8_t> whole(detail::kRecordPrefix);
      whole[0] = opcode;
      for (int i = 0; i < 8; ++i) whole[1 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
      whole.insert(whole.end(), content, content + length);
      bool stop = false;
      std::string ignored;
      ReadRecords(whole.data(), whole.size(), false, [](const Channel&, const Message&) { return true; }, &stop, &ignored);
    }
  }
  if (!records.ok()) info_.problems.push_back("the summary section is malformed");
}

}  // namespace astrodeck::mcap
