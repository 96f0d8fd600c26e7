<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10, unicast discovery between named hosts, for an
     integrator's Cyclone program (deploy/subscriber included):
       CYCLONEDDS_URI=file://$PWD/deploy/dds/cyclonedds_unicast.xml ./vacgrasp_subscriber
     (the subscriber options interface A and peer B build the same in code).
     A vacgrasp process on Cyclone takes the same from the graph, or this file
     through VACGRASP_CYCLONEDDS_CONFIG. Edit the addresses. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface address="10.0.0.2"/></Interfaces>  <!-- this host -->
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="10.0.0.1"/>  <!-- the vacgrasp host -->
        <Peer address="10.0.0.2"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
