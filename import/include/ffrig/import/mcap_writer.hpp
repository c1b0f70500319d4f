// An MCAP file writer (the format of mcap.dev's specification, major version 0): schemas and
// channels, messages in zstd-compressed chunks with their message indexes, and the summary
// (schemas, channels, chunk indexes, statistics, summary offsets) that lets Foxglove and
// PlotJuggler seek. Written here rather than vendored: Debian has no MCAP library, and the
// format needs only little-endian records, zstd (libzstd) and CRC-32 (zlib).
// The records go to a file the caller names; McapWriter::finish() ends it (data end, summary,
// footer, magic). Lengths are bounded: a message or chunk that does not fit the format's
// length fields is refused (McapError) before anything is written for it.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "ffrig/errors.hpp"

namespace ffrig::import {

/// The file cannot be written, or a record does not fit the format.
class McapError : public Error {
 public:
  using Error::Error;
};

class McapWriter {
 public:
  /// `chunk_bytes`: a chunk is compressed and written once its records reach this size.
  McapWriter(const std::string& path, const std::string& library,
             std::size_t chunk_bytes = std::size_t{1} << 20);
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A JSON Schema (encoding "jsonschema") named `name`; returns its id (1, 2, ...).
  std::uint16_t add_json_schema(const std::string& name, const std::string& schema);
  /// A channel of JSON messages (encoding "json") on `topic`; returns its id (1, 2, ...).
  std::uint16_t add_json_channel(const std::string& topic, std::uint16_t schema_id);
  /// One message; `log_time_ns` is also its publish time. Messages of a chunk may come in any
  /// time order; a chunk's index keeps the order they came in.
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, const std::string& data);
  /// Writes the chunk held so far (the next message starts a new one): a caller ends a chunk
  /// where its messages' times start over (the servo samples of the next task).
  void flush_chunk();
  /// Ends the file. @throws McapError if it cannot be written.
  void finish();

  /// Messages written per channel id.
  const std::map<std::uint16_t, std::uint64_t>& message_counts() const { return counts_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length, index_length, compressed, uncompressed;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void put(const std::string& bytes);  // to the file, into the data section's CRC
  std::string schema_record(std::uint16_t id) const;
  std::string channel_record(std::uint16_t id) const;

  std::string path_;
  std::ofstream out_;
  std::size_t chunk_bytes_;
  std::uint64_t offset_ = 0;  // bytes written so far
  std::uint32_t data_crc_ = 0;
  struct Schema {
    std::string name, data;
  };
  struct Channel {
    std::uint16_t schema;
    std::string topic;
  };
  std::vector<Schema> schemas_;    // id = index + 1
  std::vector<Channel> channels_;  // id = index + 1
  std::string chunk_;              // the records of the chunk being filled, uncompressed
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndex> chunks_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t messages_ = 0, start_time_ = 0, end_time_ = 0;
  bool finished_ = false;
};

}  // namespace ffrig::import
