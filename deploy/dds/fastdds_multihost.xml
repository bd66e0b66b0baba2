<?xml version="1.0" encoding="UTF-8"?>
<!-- hrc multi-host Fast DDS profile: unicast only on this host's address ${HRC_DDS_SELF_IP}; peers from
     HRC_DDS_PEERS (comma-separated). Used by the network-namespace tests (DDS-INTEROP.md §7). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hrc_udp_host</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>${HRC_DDS_SELF_IP}</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="hrc_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>hrc_udp_host</transport_id></userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>${HRC_DDS_SELF_IP}</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>4</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>${HRC_DDS_SELF_IP}</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>${HRC_DDS_SELF_IP}</address></udpv4></locator>
            <!--HRC_DDS_PEERS-->
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
