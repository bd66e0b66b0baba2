<?xml version="1.0" encoding="UTF-8"?>
<!-- hrc multi-host Cyclone DDS profile: unicast on ${HRC_DDS_SELF_IP}, peers from HRC_DDS_PEERS. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface address="${HRC_DDS_SELF_IP}"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers><Peer Address="${HRC_DDS_SELF_IP}"/><!--HRC_DDS_PEERS--></Peers>
      <LeaseDuration>4s</LeaseDuration>
    </Discovery>
    <Internal><GenerateKeyhash>true</GenerateKeyhash></Internal>
  </Domain>
</CycloneDDS>
