<?xml version="1.0" encoding="UTF-8"?>
<!-- OPT-IN LAN profile: Fast DDS builtin transports on every interface with multicast discovery.
     Never a default: use it only on a cell network you own (HRC_DDS_PROFILE=lan). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="hrc_participant">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>4</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
