// TeamDds implementation; see team_dds.hpp for the QoS rationale.
#include "linux_side/team/team_dds.hpp"

#include <cstring>

namespace reflex::team {

std::string_view bounded(const char* s, std::size_t cap) noexcept {
  std::size_t n = 0;
  while (n < cap && s[n]) ++n;
  return {s, n};
}

std::string dds_error(const char* what, dds_return_t rc) {
  return std::string(what) + ": " + dds_strretcode(rc);
}

dds_qos_t* make_team_qos(Duration dds_lease) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, std::chrono::duration_cast<std::chrono::nanoseconds>(dds_lease).count());
  dds_qset_destination_order(q, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);  // checked on readers and writers
  return q;
}

Result<std::unique_ptr<TeamDds>> TeamDds::create(const TeamConfig& cfg, TeamDdsOptions opt) {
  auto xml = load_profile(cfg);
  if (!xml) return Unexpected<Error>{xml.error()};
  if (opt.write_batch && xml->find("WriteBatch") == std::string::npos) {
    const auto end = xml->find("</Domain>");
    if (end == std::string::npos) return fail(Errc::parse, cfg.profile + ": no </Domain> element (a Cyclone DDS profile has one)");
    xml->insert(end, "<Internal><WriteBatch>true</WriteBatch></Internal>");
  }
  const auto domain = static_cast<dds_domainid_t>(cfg.domain);
  const dds_entity_t dom = dds_create_domain(domain, xml->c_str());
  // PRECONDITION_NOT_MET: this process already created the domain (e.g. a test with several
  // members): it keeps the first configuration.
  if (dom < 0 && dom != DDS_RETCODE_PRECONDITION_NOT_MET)
    return fail(Errc::invalid_argument, dds_error(("dds_create_domain(" + std::to_string(cfg.domain) + ", " + cfg.profile + ")").c_str(), dom) +
                                            " — check the profile (interface '" + cfg.interface + "' present? valid XML?)");
  std::unique_ptr<TeamDds> t(new TeamDds());
  dds_qos_t* pq = dds_create_qos();
  dds_qset_ignorelocal(pq, DDS_IGNORELOCAL_PARTICIPANT);
  const std::string ud = "reflex agent=" + cfg.agent + " team=" + cfg.team;
  dds_qset_userdata(pq, ud.data(), ud.size());
  t->participant_ = dds_create_participant(domain, pq, nullptr);
  dds_delete_qos(pq);
  if (t->participant_ < 0) return fail(Errc::io, dds_error("dds_create_participant", t->participant_));
  dds_guid_t g;
  if (dds_get_guid(t->participant_, &g) == DDS_RETCODE_OK) std::memcpy(t->self_.data(), g.v, 16);

  dds_qos_t* q = make_team_qos(2 * cfg.lease);
  t->item_topic_ = dds_create_topic(t->participant_, &reflex_team_RtdbItem_desc, kItemTopic, q, nullptr);
  t->beacon_topic_ = dds_create_topic(t->participant_, &reflex_team_Beacon_desc, kBeaconTopic, q, nullptr);
  if (t->item_topic_ < 0 || t->beacon_topic_ < 0) {
    dds_delete_qos(q);
    return fail(Errc::io, dds_error("dds_create_topic", t->item_topic_ < 0 ? t->item_topic_ : t->beacon_topic_));
  }
  const std::string part = opt.partition.empty() ? cfg.partition() : opt.partition;
  const char* parts[] = {part.c_str()};
  dds_qos_t* pubsub = dds_create_qos();
  dds_qset_partition(pubsub, 1, parts);
  if (opt.read) {
    const dds_entity_t sub = dds_create_subscriber(t->participant_, pubsub, nullptr);
    t->item_reader_ = dds_create_reader(sub, t->item_topic_, q, nullptr);
    t->beacon_reader_ = dds_create_reader(sub, t->beacon_topic_, q, nullptr);
    if (sub < 0 || t->item_reader_ < 0 || t->beacon_reader_ < 0) {
      dds_delete_qos(q);
      dds_delete_qos(pubsub);
      return fail(Errc::io, dds_error("dds_create_reader", t->item_reader_ < 0 ? t->item_reader_ : t->beacon_reader_));
    }
    dds_set_status_mask(t->item_reader_, DDS_DATA_AVAILABLE_STATUS);
    dds_set_status_mask(t->beacon_reader_, DDS_DATA_AVAILABLE_STATUS);
    if (opt.waitset) {
      t->waitset_ = dds_create_waitset(t->participant_);
      dds_waitset_attach(t->waitset_, t->item_reader_, t->item_reader_);
      dds_waitset_attach(t->waitset_, t->beacon_reader_, t->beacon_reader_);
    }
  }
  if (opt.write) {
    const dds_entity_t pub = dds_create_publisher(t->participant_, pubsub, nullptr);
    t->item_writer_ = dds_create_writer(pub, t->item_topic_, q, nullptr);
    t->beacon_writer_ = dds_create_writer(pub, t->beacon_topic_, q, nullptr);
    if (pub < 0 || t->item_writer_ < 0 || t->beacon_writer_ < 0) {
      dds_delete_qos(q);
      dds_delete_qos(pubsub);
      return fail(Errc::io, dds_error("dds_create_writer", t->item_writer_ < 0 ? t->item_writer_ : t->beacon_writer_));
    }
  }
  dds_delete_qos(q);
  dds_delete_qos(pubsub);
  return t;
}

TeamDds::~TeamDds() {
  clear_listeners();
  if (participant_ > 0) dds_delete(participant_);
}

Result<void> TeamDds::set_listeners(void* arg, dds_on_data_available_fn on_items, dds_on_data_available_fn on_beacons) {
  if (item_reader_ <= 0 || beacon_reader_ <= 0) return fail(Errc::invalid_argument, "set_listeners: no readers");
  listener_items_ = dds_create_listener(arg);
  listener_beacons_ = dds_create_listener(arg);
  dds_lset_data_available(listener_items_, on_items);
  dds_lset_data_available(listener_beacons_, on_beacons);
  dds_return_t rc = dds_set_listener(item_reader_, listener_items_);
  if (rc == DDS_RETCODE_OK) rc = dds_set_listener(beacon_reader_, listener_beacons_);
  if (rc != DDS_RETCODE_OK) return fail(Errc::io, dds_error("dds_set_listener", rc));
  return {};
}

void TeamDds::clear_listeners() noexcept {
  // dds_set_listener(NULL) waits for a callback in progress on that reader to return.
  if (listener_items_) {
    dds_set_listener(item_reader_, nullptr);
    dds_delete_listener(listener_items_);
    listener_items_ = nullptr;
  }
  if (listener_beacons_) {
    dds_set_listener(beacon_reader_, nullptr);
    dds_delete_listener(listener_beacons_);
    listener_beacons_ = nullptr;
  }
}

std::optional<ParticipantId> TeamDds::participant_of(dds_instance_handle_t publication) {
  if (auto it = pub_owner_.find(publication); it != pub_owner_.end()) return it->second;
  for (dds_entity_t r : {beacon_reader_, item_reader_}) {
    if (r <= 0) continue;
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(r, publication);
    if (!ep) continue;
    ParticipantId p{};
    std::memcpy(p.data(), ep->participant_key.v, 16);
    dds_builtintopic_free_endpoint(ep);
    pub_owner_.emplace(publication, p);
    return p;
  }
  return std::nullopt;
}

namespace {
void stamp_skew(SampleMeta& m, const dds_sample_info_t& info, dds_time_t wall_rx) {
  m.has_source_time = info.source_timestamp != DDS_TIME_INVALID;
  if (m.has_source_time) m.source_skew = std::chrono::nanoseconds(info.source_timestamp - wall_rx);
}
}  // namespace

std::optional<SampleMeta> TeamDds::meta_of(const reflex_team_Beacon& b, const dds_sample_info_t& info, dds_time_t wall_rx) {
  SampleMeta m;
  stamp_skew(m, info, wall_rx);
  m.team = bounded(b.team, sizeof b.team);
  m.agent = b.agent;
  m.agent_name = bounded(b.agent_name, sizeof b.agent_name);
  if (m.agent_name.empty()) m.agent_name = "?";  // a beacon must name its agent
  if (auto p = participant_of(info.publication_handle)) m.source = *p;
  if (m.source == self_) return std::nullopt;
  return m;
}

std::optional<SampleMeta> TeamDds::meta_of(const reflex_team_RtdbItem& s, const dds_sample_info_t& info, dds_time_t wall_rx) {
  SampleMeta m;
  stamp_skew(m, info, wall_rx);
  m.has_age = true;
  m.age_ms = s.age_ms;
  m.age_us_rem = s.age_us_rem;
  m.team = bounded(s.team, sizeof s.team);
  m.agent = s.agent;
  m.is_item = true;
  m.item = s.item;
  m.payload_size = s.payload._length;
  if (auto p = participant_of(info.publication_handle)) m.source = *p;
  if (m.source == self_) return std::nullopt;
  return m;
}

int TeamDds::matched_beacon_writers() const {
  if (beacon_reader_ <= 0) return 0;
  const dds_return_t n = dds_get_matched_publications(beacon_reader_, nullptr, 0);
  return n < 0 ? 0 : static_cast<int>(n);
}

}  // namespace reflex::team
