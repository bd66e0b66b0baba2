<?xml version="1.0" encoding="UTF-8"?>
<!-- hrc default Cyclone DDS profile: loopback only, no multicast, unicast discovery on 127.0.0.1.
     GenerateKeyhash lets Fast DDS see Cyclone disposes (../../../shared/DDS-INTEROP.md §1.6). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers><Peer Address="127.0.0.1"/></Peers>
      <LeaseDuration>4s</LeaseDuration>
    </Discovery>
    <!-- Fragments of large samples are held in the receive-buffer pool until complete: the 1 MiB
         default cannot hold several 0.5-1 MB samples from different writers, which are then lost. -->
    <Sizing><ReceiveBufferSize>16MiB</ReceiveBufferSize></Sizing>
    <Internal>
      <GenerateKeyhash>true</GenerateKeyhash>
      <SocketReceiveBufferSize min="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
