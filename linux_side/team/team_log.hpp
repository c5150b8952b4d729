// Team recordings in MCAP: Recorder writes every team sample the monitor takes with its
// reception time (log_time, ns since the Unix epoch) and its DDS source timestamp
// (publish_time); Replayer feeds a recording back into a TeamView as if live, at any speed, with
// seek. Messages are the samples' XCDR1 little-endian encoding (message encoding "cdr") with the
// IDL as the schema (encoding "omgidl", names reflex_team::RtdbItem / reflex_team::Beacon), so
// Foxglove and any CDR + IDL reader decode them without reflex.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "linux_side/team/mcap.hpp"
#include "linux_side/team/team_view.hpp"

namespace reflex::team {

inline constexpr const char* kItemSchemaName = "reflex_team::RtdbItem";
inline constexpr const char* kBeaconSchemaName = "reflex_team::Beacon";

class Recorder final : public SampleSink {
 public:
  /// [init-only] Create `path`; channel metadata names the team and partition.
  static Result<std::unique_ptr<Recorder>> create(const std::string& path, const TeamConfig& cfg);
  void on_item(const reflex_team_RtdbItem& s, dds_time_t source_time, dds_time_t rx_wall) override;
  void on_beacon(const reflex_team_Beacon& b, dds_time_t source_time, dds_time_t rx_wall) override;
  /// [non-rt] Finish the file. Errors so far (disk full...) are counted and the first is kept.
  Result<void> close();
  std::uint64_t messages() const noexcept { return writer_.messages(); }
  std::uint64_t failures() const noexcept { return failures_; }
  const std::string& first_error() const noexcept { return first_error_; }

 private:
  explicit Recorder(mcap::Writer w) : writer_(std::move(w)) {}
  void write(std::uint16_t channel, const void* sample, const dds_topic_descriptor_t& desc, dds_time_t source, dds_time_t rx);
  mcap::Writer writer_;
  std::uint16_t item_channel_ = 0, beacon_channel_ = 0;
  std::uint64_t failures_ = 0;
  std::string first_error_;
};

/// [non-rt] XCDR1 little-endian with its 4-byte encapsulation header, as on the wire.
std::vector<std::uint8_t> encode_cdr(const void* sample, const dds_topic_descriptor_t& desc);
/// [non-rt] Decode into `sample` (zeroed by the caller; free with dds_stream_free_sample); false
/// when the bytes are not a valid encoding of that type (checked before reading).
bool decode_cdr(std::span<const std::uint8_t> bytes, void* sample, const dds_topic_descriptor_t& desc);

class Replayer {
 public:
  /// [non-rt] Open a recording; refuses one without the reflex channels.
  static Result<Replayer> open(const std::string& path);
  std::size_t size() const noexcept { return reader_.messages().size(); }
  /// Reception times of the first and last message (ns since the epoch).
  std::uint64_t begin_ns() const noexcept { return begin_; }
  std::uint64_t end_ns() const noexcept { return end_; }
  /// Where the replay stands (ns since the epoch): every message up to it has been fed.
  std::uint64_t position_ns() const noexcept { return pos_ns_; }
  std::uint64_t decode_failures() const noexcept { return bad_; }
  std::uint64_t fed() const noexcept { return next_; }

  /// [non-rt] Feed `view` every message with log_time <= t (ns since the epoch), in order, and set
  /// the view's clock to t. Earlier than the position: the view is reset and fed from the start
  /// (seek backwards).
  void advance_to(std::uint64_t t, TeamView& view);

 private:
  explicit Replayer(mcap::Reader r) : reader_(std::move(r)) {}
  mcap::Reader reader_;
  std::uint16_t item_channel_ = 0xffff, beacon_channel_ = 0xffff;
  std::uint64_t begin_ = 0, end_ = 0, pos_ns_ = 0, bad_ = 0;
  std::size_t next_ = 0;
};

/// The TimePoint a recorded wall-clock time maps to in a replaying TeamView.
inline TimePoint replay_time(std::uint64_t ns) { return TimePoint(std::chrono::nanoseconds(static_cast<std::int64_t>(ns))); }

}  // namespace reflex::team
