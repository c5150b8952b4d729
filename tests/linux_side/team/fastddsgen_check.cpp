// Built only from what eProsima's fastddsgen generates for linux_side/team/idl/reflex_team.idl
// and Debian's Fast DDS: a Beacon and an RtdbItem through Fast DDS's own CDR serialisation and
// back. Proves another vendor's IDL compiler and runtime take the team's types unchanged.
#include <fastrtps/rtps/common/SerializedPayload.h>

#include <cstdio>

#include "reflex_teamPubSubTypes.h"

int main() {
  reflex_team::Beacon b;
  b.agent(3);
  b.team("blue");
  b.agent_name("robot3");
  b.cycle_us(50000);
  b.links()[5].rtt_us(40000);
  b.links()[5].echo_tx_us(123456789ULL);
  b.rejected()[7] = 2;
  reflex_team::BeaconPubSubType bt;
  eprosima::fastrtps::rtps::SerializedPayload_t pb(bt.m_typeSize);
  if (!bt.serialize(&b, &pb)) return std::puts("Beacon: serialize failed"), 1;
  reflex_team::Beacon b2;
  if (!bt.deserialize(&pb, &b2)) return std::puts("Beacon: deserialize failed"), 1;
  const bool beacon_ok = b2.agent() == 3 && b2.team() == "blue" && b2.agent_name() == "robot3" && b2.cycle_us() == 50000 &&
                         b2.links()[5].rtt_us() == 40000 && b2.links()[5].echo_tx_us() == 123456789ULL && b2.rejected()[7] == 2;

  reflex_team::RtdbItem it;
  it.agent(2);
  it.item(4);
  it.team("blue");
  it.age_ms(17);
  it.version(9);
  it.payload(std::vector<uint8_t>(48, 0x5a));
  reflex_team::RtdbItemPubSubType itt;
  eprosima::fastrtps::rtps::SerializedPayload_t pi(itt.m_typeSize);
  reflex_team::RtdbItem it2;
  const bool item_ok = itt.serialize(&it, &pi) && itt.deserialize(&pi, &it2) && it2.item() == 4 && it2.version() == 9 &&
                       it2.payload().size() == 48 && it2.payload()[47] == 0x5a;
  std::printf("fastddsgen types: Beacon %s (%u bytes serialised), RtdbItem %s (%u bytes)\n", beacon_ok ? "ok" : "WRONG", pb.length,
              item_ok ? "ok" : "WRONG", pi.length);
  return beacon_ok && item_ok ? 0 : 1;
}
