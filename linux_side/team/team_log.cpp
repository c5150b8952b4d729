// Recorder / Replayer; see team_log.hpp. CDR through Cyclone's own stream functions with the
// idlc-generated type descriptors, so the bytes are exactly what Cyclone puts on the wire.
#include "linux_side/team/team_log.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>

#include <algorithm>
#include <cstring>

#include "reflex_team_idl_text.hpp"  // kTeamIdl: idl/reflex_team.idl, embedded at configure time

namespace reflex::team {
namespace {
constexpr std::uint8_t kCdrLe[4] = {0x00, 0x01, 0x00, 0x00};  // encapsulation: CDR, little endian
std::uint64_t ns_or(dds_time_t t, dds_time_t fallback) { return static_cast<std::uint64_t>(t == DDS_TIME_INVALID ? fallback : t); }
}  // namespace

std::vector<std::uint8_t> encode_cdr(const void* sample, const dds_topic_descriptor_t& desc) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, CDR_ENC_VERSION_1);
  dds_stream_writeLE(&os, static_cast<const char*>(sample), desc.m_ops);
  std::vector<std::uint8_t> out(sizeof kCdrLe + os.x.m_index);
  std::memcpy(out.data(), kCdrLe, sizeof kCdrLe);
  if (os.x.m_index) std::memcpy(out.data() + sizeof kCdrLe, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

bool decode_cdr(std::span<const std::uint8_t> bytes, void* sample, const dds_topic_descriptor_t& desc) {
  if (bytes.size() < 4 || bytes[0] != 0x00 || (bytes[1] != 0x00 && bytes[1] != 0x01)) return false;
  const bool little = bytes[1] == 0x01;
  std::vector<char> body(bytes.begin() + 4, bytes.end());
  if (body.size() > UINT32_MAX) return false;
  std::uint32_t off = 0;
  // Validates every length and bound against the buffer (and byte-swaps to native order).
  if (!dds_stream_normalize_data(body.data(), &off, static_cast<std::uint32_t>(body.size()), !little, CDR_ENC_VERSION_1, desc.m_ops))
    return false;
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(body.size()), body.data(), CDR_ENC_VERSION_1);
  dds_stream_read(&is, static_cast<char*>(sample), desc.m_ops);
  dds_istream_fini(&is);
  return true;
}

Result<std::unique_ptr<Recorder>> Recorder::create(const std::string& path, const TeamConfig& cfg) {
  auto w = mcap::Writer::create(path, "reflex-monitor");
  if (!w) return Unexpected<Error>{w.error()};
  std::unique_ptr<Recorder> r(new Recorder(std::move(*w)));
  auto si = r->writer_.add_schema(kItemSchemaName, "omgidl", kTeamIdl);
  auto sb = r->writer_.add_schema(kBeaconSchemaName, "omgidl", kTeamIdl);
  if (!si || !sb) return Unexpected<Error>{(!si ? si : sb).error()};
  const std::map<std::string, std::string> meta = {{"team", cfg.team}, {"partition", cfg.partition()}, {"domain", std::to_string(cfg.domain)}};
  auto ci = r->writer_.add_channel(*si, kItemTopic, "cdr", meta);
  auto cb = r->writer_.add_channel(*sb, kBeaconTopic, "cdr", meta);
  if (!ci || !cb) return Unexpected<Error>{(!ci ? ci : cb).error()};
  r->item_channel_ = *ci;
  r->beacon_channel_ = *cb;
  return r;
}

void Recorder::write(std::uint16_t channel, const void* sample, const dds_topic_descriptor_t& desc, dds_time_t source, dds_time_t rx) {
  const auto bytes = encode_cdr(sample, desc);
  auto r = writer_.write(channel, ns_or(rx, 0), ns_or(source, rx), bytes);
  if (!r) {
    if (failures_++ == 0) first_error_ = r.error().message;
  }
}

void Recorder::on_item(const reflex_team_RtdbItem& s, dds_time_t source_time, dds_time_t rx_wall) {
  write(item_channel_, &s, reflex_team_RtdbItem_desc, source_time, rx_wall);
}
void Recorder::on_beacon(const reflex_team_Beacon& b, dds_time_t source_time, dds_time_t rx_wall) {
  write(beacon_channel_, &b, reflex_team_Beacon_desc, source_time, rx_wall);
}

Result<void> Recorder::close() { return writer_.close(); }

Result<Replayer> Replayer::open(const std::string& path) {
  auto r = mcap::Reader::open(path);
  if (!r) return Unexpected<Error>{r.error()};
  Replayer p(std::move(*r));
  for (const auto& [id, ch] : p.reader_.channels()) {
    if (ch.message_encoding != "cdr") continue;
    if (ch.topic == kItemTopic) p.item_channel_ = id;
    if (ch.topic == kBeaconTopic) p.beacon_channel_ = id;
  }
  if (p.item_channel_ == 0xffff && p.beacon_channel_ == 0xffff)
    return fail(Errc::invalid_argument, path + ": no '" + std::string(kItemTopic) + "' or '" + kBeaconTopic + "' channel with cdr messages");
  const auto& m = p.reader_.messages();
  if (!m.empty()) {
    p.begin_ = m.front().log_time;
    p.end_ = m.front().log_time;
    for (const auto& x : m) p.end_ = std::max(p.end_, x.log_time);
    p.pos_ns_ = p.begin_;
  }
  return p;
}

void Replayer::advance_to(std::uint64_t t, TeamView& view) {
  if (t < pos_ns_ && next_ > 0) {  // seek backwards: replay from the start
    view.reset();
    next_ = 0;
  }
  const auto& msgs = reader_.messages();
  while (next_ < msgs.size() && msgs[next_].log_time <= t) {
    const auto& m = msgs[next_++];
    const TimePoint rx = replay_time(m.log_time);
    view.set_now(rx);
    const auto skew = std::optional<Duration>(std::chrono::nanoseconds(static_cast<std::int64_t>(m.publish_time - m.log_time)));
    if (m.channel_id == item_channel_) {
      reflex_team_RtdbItem s;
      std::memset(&s, 0, sizeof s);
      if (decode_cdr(reader_.data(m), &s, reflex_team_RtdbItem_desc)) view.ingest_item(s, rx, skew);
      else ++bad_;
      dds_stream_free_sample(&s, reflex_team_RtdbItem_desc.m_ops);
    } else if (m.channel_id == beacon_channel_) {
      reflex_team_Beacon b;
      std::memset(&b, 0, sizeof b);
      if (decode_cdr(reader_.data(m), &b, reflex_team_Beacon_desc)) view.ingest_beacon(b, rx, skew);
      else ++bad_;
      dds_stream_free_sample(&b, reflex_team_Beacon_desc.m_ops);
    }
  }
  pos_ns_ = t;
  view.set_now(replay_time(t));
}

}  // namespace reflex::team
