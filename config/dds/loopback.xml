<?xml version="1.0" encoding="utf-8"?>
<!-- reflex team DDS profile: loopback only (the default). Works on any machine, including one
     whose lo has no multicast: discovery by unicast to 127.0.0.1, each participant on its own
     port pair picked automatically (ParticipantIndex auto), peers probed on the ports of indices
     0..MaxAutoParticipantIndex. Every robot, base station and monitor of a test on one host. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- 5 robots + base station + monitors + test tools, with room to spare -->
      <MaxAutoParticipantIndex>24</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <!-- Short SPDP interval: a restarted agent is discovered within a team period or two -->
      <SPDPInterval>200ms</SPDPInterval>
    </Discovery>
  </Domain>
</CycloneDDS>
