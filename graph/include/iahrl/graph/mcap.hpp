#pragma once
// MCAP files (the format `ros2 bag` writes by default since Iron), written and read by hand:
// no MCAP library is packaged for Debian. Records follow the MCAP specification: a header, then
// chunks (zstd, lz4 or uncompressed, with CRC-32 from zlib) each followed by its message
// indexes, a data-end record, and a summary (schemas, channels, statistics, chunk and metadata
// indexes) with summary offsets and a footer. The reader also scans files without a summary
// (a recording killed mid-way), stopping at the first incomplete record.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "iahrl/graph/errors.hpp"

namespace iahrl::graph::mcap {

// Unreadable, unwritable or malformed files; the message names the file and what is wrong.
class McapError : public GraphError {
 public:
  using GraphError::GraphError;
};

enum class Compression : uint8_t { kNone, kZstd, kLz4 };
Compression parse_compression(const std::string& name);  // "zstd" | "lz4" | "none"; throws

struct Schema {
  uint16_t id = 0;
  std::string name;      // "pkg/msg/T"
  std::string encoding;  // "ros2msg"
  std::string data;      // the concatenated .msg definition
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;                            // ROS name
  std::string message_encoding;                 // "cdr"
  std::map<std::string, std::string> metadata;  // "offered_qos_profiles": YAML
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // ns since epoch, when received
  uint64_t publish_time = 0;  // ns since epoch, the writer's source timestamp
  const uint8_t* data = nullptr;
  std::size_t size = 0;
};

struct Statistics {
  uint64_t message_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint32_t chunk_count = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;

  // Counts one message of `channel` logged at `log_time`.
  void add(uint16_t channel, uint64_t log_time) {
    message_start_time = message_count == 0 ? log_time : std::min(message_start_time, log_time);
    message_end_time = std::max(message_end_time, log_time);
    ++message_count;
    ++channel_message_counts[channel];
  }
};

class Writer {
 public:
  struct Options {
    std::string profile = "ros2";
    Compression compression = Compression::kZstd;
    std::size_t chunk_size = 1 << 20;  // uncompressed bytes per chunk: the most a crash loses
  };

  // Creates (truncates) `path`. Throws McapError naming the path and the system's reason.
  Writer(const std::string& path, Options options);
  // Closes the file if close() was not called; errors are swallowed (call close() to see them).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  uint16_t add_schema(const std::string& name, const std::string& encoding,
                      const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic,
                       const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata);
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& entries);

  // Appends a message; a full chunk is compressed and written. Throws McapError on an I/O error
  // (e.g. a full disk): the file then keeps every chunk completed before it.
  void write(const Message& message);
  // Writes the last chunk, the summary and the footer, and closes. Idempotent. Throws McapError
  // on an I/O error, after closing the descriptor.
  void close();

  const Statistics& statistics() const noexcept { return stats_; }
  const std::string& path() const noexcept { return path_; }

 private:
  void flush_chunk();
  void put(const std::string& bytes);  // to the file, tracking offset and data CRC

  std::string path_;
  Options options_;
  int fd_ = -1;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::string> chunk_indexes_;  // serialized Chunk Index records
  std::vector<std::string> metadata_indexes_;
  std::string chunk_;  // uncompressed records of the open chunk
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_messages_;
  Statistics stats_;
};

struct Summary {
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  Statistics statistics;
  std::map<std::string, std::map<std::string, std::string>> metadata;
  bool has_summary = false;  // read from the footer's summary section
  bool truncated = false;    // the data ends inside a record (e.g. after kill -9)
};

class Reader {
 public:
  // Opens and checks the leading magic and the header. Throws McapError for an unreadable or
  // non-MCAP file.
  explicit Reader(const std::string& path);
  ~Reader();

  const std::string& profile() const noexcept { return profile_; }
  // From the summary section when the file has an intact one, else by scanning the data.
  Summary summary();
  // Every message in file order, with its channel; stops quietly at a truncated tail.
  void for_each_message(const std::function<void(const Channel&, const Message&)>& visit);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string profile_;
};

// Rewrites a file without a valid summary (a killed recording) as a complete MCAP file with
// every message that was completely written. Returns the number of messages kept.
uint64_t reindex(const std::string& path, Compression compression = Compression::kZstd);

}  // namespace iahrl::graph::mcap
