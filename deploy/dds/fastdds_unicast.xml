<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.9, unicast discovery between named hosts (no multicast: a cell
     network that filters it, or lo). For an integrator's own Fast DDS program:
       FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/fastdds_unicast.xml ./my_subscriber
     vacgrasp processes take the same from the graph (dds.interfaces, dds.initial_peers).
     Edit the addresses: every host of the cell, this one included. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="vacgrasp_unicast" is_default_profile="true">
    <rtps>
      <builtin>
        <initialPeersList>
          <locator><udpv4><address>10.0.0.1</address></udpv4></locator>  <!-- the vacgrasp host -->
          <locator><udpv4><address>10.0.0.2</address></udpv4></locator>  <!-- the HMI / PLC runtime -->
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
