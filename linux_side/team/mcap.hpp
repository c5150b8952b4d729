// MCAP (the log format of Foxglove and ROS 2 bags, mcap.dev spec v0) — a minimal writer and reader
// of our own: Debian 12 packages no MCAP library (the reference C++ one is header-only upstream,
// not in Debian), so this implements just the records reflex needs — Header, Schema, Channel,
// Message, DataEnd, Footer, unchunked and uncompressed, no summary section — and nothing else.
// The files are checked by an independent reader (@mcap/core from npm) in the tests.
// Guarantees: the writer emits records in spec order and flushes each message; the reader
// validates every length against the file before reading and refuses (with the byte offset)
// a file that is truncated, has a bad magic or a record that overruns.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "shared/error.hpp"

namespace reflex::team::mcap {

class Writer {
 public:
  /// [init-only] Create (truncate) `path` and write the magic and the Header (profile "",
  /// library `library`).
  static Result<Writer> create(const std::string& path, const std::string& library);
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;
  ~Writer();  // close(): DataEnd, Footer, magic

  /// [non-rt] Register a schema (e.g. encoding "omgidl", data the IDL text); returns its id (>= 1).
  Result<std::uint16_t> add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// [non-rt] Register a channel (topic, message encoding e.g. "cdr") on `schema`; its id.
  Result<std::uint16_t> add_channel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                                    const std::map<std::string, std::string>& metadata = {});
  /// [non-rt] One message; times in ns since the Unix epoch.
  Result<void> write(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, std::span<const std::uint8_t> data);
  /// [non-rt] Finish the file (idempotent).
  Result<void> close();
  std::uint64_t messages() const noexcept { return messages_; }

 private:
  Writer() = default;
  Result<void> record(std::uint8_t op, const std::vector<std::uint8_t>& body);
  std::FILE* f_ = nullptr;
  std::string path_;
  std::uint16_t next_schema_ = 1, next_channel_ = 0;
  std::uint32_t seq_ = 0;
  std::uint64_t messages_ = 0;
};

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};
struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::size_t offset = 0, size = 0;  // the data, in Reader::bytes()
};

/// The whole file in memory, parsed: schemas, channels and the messages in file order.
class Reader {
 public:
  /// [non-rt] Read and validate `path`. Chunked or compressed files are refused with a clear
  /// message (this reader handles what Writer writes and any unchunked file).
  static Result<Reader> open(const std::string& path);
  const std::map<std::uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }
  const std::vector<Message>& messages() const noexcept { return messages_; }
  std::span<const std::uint8_t> data(const Message& m) const noexcept { return {bytes_.data() + m.offset, m.size}; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Message> messages_;
};

}  // namespace reflex::team::mcap
