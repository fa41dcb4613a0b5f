<?xml version="1.0" encoding="UTF-8"?>
<!-- apnav's default Cyclone DDS configuration: all traffic on the loopback interface, unicast
     discovery to 127.0.0.1 (Linux loopback has no multicast). To reach a robot on a network, point
     --dds-config (or CYCLONEDDS_URI) at a configuration naming that interface instead. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
