// The MCAP record layouts (mcap.hpp has the file layout): opcodes, a builder that appends
// little-endian fields, and a bounds-checked parser. Shared by the writer and the reader so
// each layout is written down once.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>

namespace astrodeck::mcap::detail {

inline constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Opcode (1 byte) + content length (8 bytes).
inline constexpr std::size_t kRecordPrefix = 9;

// Appends fields to a byte string.
class Builder {
 public:
  void U8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U16(std::uint16_t v) { Little(v, 2); }
  void U32(std::uint32_t v) { Little(v, 4); }
  void U64(std::uint64_t v) { Little(v, 8); }
  void String(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  void Raw(const void* data, std::size_t size) { out_.append(static_cast<const char*>(data), size); }
  void StringMap(const std::map<std::string, std::string>& map) {
    Builder body;
    for (const auto& [key, value] : map) {
      body.String(key);
      body.String(value);
    }
    U32(static_cast<std::uint32_t>(body.out_.size()));
    out_ += body.out_;
  }
  std::string& bytes() { return out_; }

  // A whole record: opcode, content length, content.
  static std::string Record(Opcode opcode, const std::string& content) {
    Builder record;
    record.U8(opcode);
    record.U64(content.size());
    record.out_ += content;
    return record.out_;
  }

 private:
  void Little(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
  std::string out_;
};

// Reads fields from [data, data + size); every read is checked, and a short field sets ok()
// false (the caller reports the record as malformed).
class Parser {
 public:
  Parser(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t U8() { return static_cast<std::uint8_t>(Little(1)); }
  std::uint16_t U16() { return static_cast<std::uint16_t>(Little(2)); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Little(4)); }
  std::uint64_t U64() { return Little(8); }
  std::string String() {
    const std::uint32_t n = U32();
    if (!Has(n)) return {};
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> StringMap() {
    std::map<std::string, std::string> map;
    const std::uint32_t n = U32();
    if (!Has(n)) return map;
    Parser body(data_ + pos_, n);
    while (body.ok() && body.remaining() > 0) {
      std::string key = body.String();
      std::string value = body.String();
      if (body.ok()) map[key] = value;
    }
    if (!body.ok()) ok_ = false;
    pos_ += n;
    return map;
  }
  // The next n bytes (nullptr and ok() false if fewer remain).
  const std::uint8_t* Bytes(std::uint64_t n) {
    if (!Has(n)) return nullptr;
    const std::uint8_t* p = data_ + pos_;
    pos_ += static_cast<std::size_t>(n);
    return p;
  }
  std::size_t remaining() const { return size_ - pos_; }
  std::size_t position() const { return pos_; }
  bool ok() const { return ok_; }

 private:
  bool Has(std::uint64_t n) {
    if (!ok_ || n > size_ - pos_) {
      ok_ = false;
      return false;
    }
    return true;
  }
  std::uint64_t Little(int bytes) {
    if (!Has(static_cast<std::uint64_t>(bytes))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(data_[pos_ + i]) << (8 * i);
    pos_ += static_cast<std::size_t>(bytes);
    return v;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// The record contents of the definitions, shared by the data and summary sections.
std::string SchemaContent(std::uint16_t id, const std::string& name, const std::string& encoding,
                          const std::string& data);
std::string ChannelContent(std::uint16_t id, std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding, const std::map<std::string, std::string>& metadata);

}  // namespace astrodeck::mcap::detail
