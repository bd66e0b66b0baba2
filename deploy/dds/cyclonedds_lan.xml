<?xml version="1.0" encoding="UTF-8"?>
<!-- OPT-IN LAN profile: Cyclone picks the best interface and uses multicast discovery.
     Never a default: use it only on a cell network you own (HRC_DDS_PROFILE=lan). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Discovery><LeaseDuration>4s</LeaseDuration></Discovery>
    <Internal><GenerateKeyhash>true</GenerateKeyhash></Internal>
  </Domain>
</CycloneDDS>
