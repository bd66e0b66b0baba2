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
    <!-- Fragments of large samples are held in the receive-buffer pool until complete: the 1 MiB
         default cannot hold several 0.5-1 MB samples from different writers, which are then lost. -->
    <Sizing><ReceiveBufferSize>16MiB</ReceiveBufferSize></Sizing>
    <Internal><GenerateKeyhash>true</GenerateKeyhash>
      <SocketReceiveBufferSize min="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
