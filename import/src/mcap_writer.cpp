#include "ffrig/import/mcap_writer.hpp"

#include <fmt/format.h>
#include <zlib.h>
#include <zstd.h>

#include <limits>

namespace ffrig::import {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";  // 8 bytes: the file starts and ends with them
constexpr std::size_t kMagicBytes = 8;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// The specification's serialization: little-endian integers, strings and byte arrays with a
// uint32 length, records as opcode, uint64 content length, content.
class Bytes {
 public:
  Bytes& u8(std::uint8_t v) { return le(v, 1); }
  Bytes& u16(std::uint16_t v) { return le(v, 2); }
  Bytes& u32(std::uint32_t v) { return le(v, 4); }
  Bytes& u64(std::uint64_t v) { return le(v, 8); }
  Bytes& str(const std::string& s) {
    u32(fits_u32(s.size(), "a string"));
    s_ += s;
    return *this;
  }
  Bytes& raw(const std::string& s) {
    s_ += s;
    return *this;
  }
  std::string record(std::uint8_t opcode) const {
    Bytes r;
    r.u8(opcode).u64(s_.size()).raw(s_);
    return r.s_;
  }
  const std::string& bytes() const { return s_; }

  static std::uint32_t fits_u32(std::size_t n, const char* what) {
    if (n > std::numeric_limits<std::uint32_t>::max())
      throw McapError(
          fmt::format("MCAP: {} of {} bytes is longer than the format allows", what, n));
    return static_cast<std::uint32_t>(n);
  }

 private:
  Bytes& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) s_ += static_cast<char>((v >> (8 * i)) & 0xffu);
    return *this;
  }
  std::string s_;
};

std::uint32_t crc32_of(std::uint32_t crc, const std::string& s) {
  // zlib's crc32 takes uInt lengths; the chunks and summary here are far below 4 GiB.
  return static_cast<std::uint32_t>(
      crc32(crc, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
}

std::string zstd_compressed(const std::string& in) {
  std::string out(ZSTD_compressBound(in.size()), '\0');
  const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
  if (ZSTD_isError(n))
    throw McapError(fmt::format("MCAP: zstd could not compress a chunk: {}", ZSTD_getErrorName(n)));
  out.resize(n);
  return out;
}

}  // namespace

McapWriter::McapWriter(const std::string& path, const std::string& library, std::size_t chunk_bytes)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc), chunk_bytes_(chunk_bytes) {
  if (!out_) throw McapError(fmt::format("{}: cannot be written", path));
  put(std::string(kMagic, kMagicBytes));
  put(Bytes().str("").str(library).record(kHeader));  // no well-known profile: plain JSON
}

std::uint16_t McapWriter::add_json_schema(const std::string& name, const std::string& schema) {
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max())
    throw McapError("MCAP: too many schemas");
  schemas_.push_back({name, schema});
  const auto id = static_cast<std::uint16_t>(schemas_.size());
  put(schema_record(id));
  return id;
}

std::uint16_t McapWriter::add_json_channel(const std::string& topic, std::uint16_t schema_id) {
  if (schema_id == 0 || schema_id > schemas_.size())
    throw McapError(fmt::format("MCAP: channel {}: no schema {}", topic, schema_id));
  if (channels_.size() >= std::numeric_limits<std::uint16_t>::max())
    throw McapError("MCAP: too many channels");
  channels_.push_back({schema_id, topic});
  const auto id = static_cast<std::uint16_t>(channels_.size());
  put(channel_record(id));
  return id;
}

std::string McapWriter::schema_record(std::uint16_t id) const {
  const Schema& s = schemas_[id - 1u];
  return Bytes()
      .u16(id)
      .str(s.name)
      .str("jsonschema")
      .u32(Bytes::fits_u32(s.data.size(), "a schema"))
      .raw(s.data)
      .record(kSchema);
}

std::string McapWriter::channel_record(std::uint16_t id) const {
  const Channel& c = channels_[id - 1u];
  return Bytes().u16(id).u16(c.schema).str(c.topic).str("json").u32(0).record(kChannel);
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                       const std::string& data) {
  if (channel_id == 0 || channel_id > channels_.size())
    throw McapError(fmt::format("MCAP: a message on channel {}, which was not added", channel_id));
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (messages_ == 0) start_time_ = end_time_ = log_time_ns;
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += Bytes()
                .u16(channel_id)
                .u32(sequence_[channel_id]++)
                .u64(log_time_ns)
                .u64(log_time_ns)
                .raw(data)
                .record(kMessage);
  ++counts_[channel_id];
  ++messages_;
  if (chunk_.size() >= chunk_bytes_) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  const std::string compressed = zstd_compressed(chunk_);
  ChunkIndex index{chunk_start_, chunk_end_, offset_, 0, 0, compressed.size(), chunk_.size(), {}};
  const std::string chunk = Bytes()
                                .u64(chunk_start_)
                                .u64(chunk_end_)
                                .u64(chunk_.size())
                                .u32(crc32_of(0, chunk_))
                                .str("zstd")
                                .u64(compressed.size())
                                .raw(compressed)
                                .record(kChunk);
  put(chunk);
  index.length = chunk.size();
  // One message index per channel of the chunk, right after it (the specification's order).
  for (const auto& [channel, entries] : chunk_index_) {
    Bytes list;
    for (const auto& [time, at] : entries) list.u64(time).u64(at);
    const std::string record = Bytes()
                                   .u16(channel)
                                   .u32(Bytes::fits_u32(list.bytes().size(), "a message index"))
                                   .raw(list.bytes())
                                   .record(kMessageIndex);
    index.index_offsets[channel] = offset_;
    index.index_length += record.size();
    put(record);
  }
  chunks_.push_back(index);
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::put(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw McapError(fmt::format("{}: cannot be written", path_));
  offset_ += bytes.size();
  data_crc_ = crc32_of(data_crc_, bytes);
}

void McapWriter::finish() {
  if (finished_) return;
  flush_chunk();
  put(Bytes().u32(data_crc_).record(kDataEnd));  // the CRC of every byte before this record

  // The summary, grouped by opcode, each group's place in a summary offset record.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::string> offsets;
  auto group = [&](std::uint8_t opcode, const std::string& records) {
    if (records.empty()) return;
    offsets.push_back(Bytes()
                          .u8(opcode)
                          .u64(summary_start + summary.size())
                          .u64(records.size())
                          .record(kSummaryOffset));
    summary += records;
  };
  std::string records;
  for (std::size_t i = 1; i <= schemas_.size(); ++i)
    records += schema_record(static_cast<std::uint16_t>(i));
  group(kSchema, records);
  records.clear();
  for (std::size_t i = 1; i <= channels_.size(); ++i)
    records += channel_record(static_cast<std::uint16_t>(i));
  group(kChannel, records);
  records.clear();
  for (const ChunkIndex& c : chunks_) {
    Bytes map;
    for (const auto& [channel, at] : c.index_offsets) map.u16(channel).u64(at);
    records += Bytes()
                   .u64(c.start_time)
                   .u64(c.end_time)
                   .u64(c.offset)
                   .u64(c.length)
                   .u32(Bytes::fits_u32(map.bytes().size(), "a chunk index"))
                   .raw(map.bytes())
                   .u64(c.index_length)
                   .str("zstd")
                   .u64(c.compressed)
                   .u64(c.uncompressed)
                   .record(kChunkIndex);
  }
  group(kChunkIndex, records);
  Bytes counts;
  for (std::size_t i = 1; i <= channels_.size();
       ++i) {  // every channel, those without messages too
    const auto n = counts_.find(static_cast<std::uint16_t>(i));
    counts.u16(static_cast<std::uint16_t>(i)).u64(n == counts_.end() ? 0 : n->second);
  }
  group(kStatistics, Bytes()
                         .u64(messages_)
                         .u16(static_cast<std::uint16_t>(schemas_.size()))
                         .u32(static_cast<std::uint32_t>(channels_.size()))
                         .u32(0)  // attachments
                         .u32(0)  // metadata
                         .u32(static_cast<std::uint32_t>(chunks_.size()))
                         .u64(start_time_)
                         .u64(end_time_)
                         .u32(Bytes::fits_u32(counts.bytes().size(), "the statistics"))
                         .raw(counts.bytes())
                         .record(kStatistics));
  const std::uint64_t offsets_start = summary_start + summary.size();
  for (const std::string& o : offsets) summary += o;
  put(summary);

  // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC.
  const std::string footer_head =
      Bytes().u8(kFooter).u64(8 + 8 + 4).u64(summary_start).u64(offsets_start).bytes();
  const std::uint32_t summary_crc = crc32_of(crc32_of(0, summary), footer_head);
  put(footer_head + Bytes().u32(summary_crc).bytes());
  put(std::string(kMagic, kMagicBytes));
  out_.close();
  if (!out_) throw McapError(fmt::format("{}: cannot be written", path_));
  finished_ = true;
}

}  // namespace ffrig::import
