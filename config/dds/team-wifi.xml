<?xml version="1.0" encoding="utf-8"?>
<!-- reflex team DDS profile: the team's Wi-Fi (or any shared LAN, e.g. the test's veth bridge).
     Interface: the REFLEX_DDS_INTERFACE variable below (robot config team.interface, --interface,
     the environment, or wlan0).
     Multicast for discovery only (SPDP): on 802.11 multicast goes out at the lowest basic rate and
     is never acknowledged, so data goes unicast to each team-mate; at 5 robots x ~10 items per
     100 ms that is a few hundred small datagrams a second. MaxMessageSize under the Wi-Fi MTU keeps
     each burst free of IP fragmentation (a lost fragment loses the whole datagram). Teams are kept
     apart by partition (and, where the tournament allows, by domain id): the other team's robots
     may be on the same channel. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${REFLEX_DDS_INTERFACE:-wlan0}" multicast="true"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
      <MaxMessageSize>1400B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
      <SPDPInterval>500ms</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
