<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.9 discovery server: every participant talks discovery only
     with one server instead of with every other participant (many hosts, or
     a network without multicast). Run the server on one host (either form):
       fastdds discovery -i 0 -l 10.0.0.1 -p 11811
       FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/fastdds_discovery_server.xml fastdds discovery -x vacgrasp_discovery_server
     and make every participant a client: vacgrasp processes and your own programs,
       FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/fastdds_discovery_server.xml vacgrasp run ...
     (the default profile below is the client; or ROS_DISCOVERY_SERVER=10.0.0.1:11811,
     which Fast DDS reads without ROS). A CLIENT learns only of the endpoints it
     matches: tools that discover topics first (vacgrasp topic list / echo, a recorder
     with all: true) need the SUPER_CLIENT profile: put is_default_profile on it in a
     copy of this file for them. Server id 0 has the GUID prefix
     44.53.00.5f.45.50.52.4f.53.49.4d.41. Edit 10.0.0.1 to the server's address. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="vacgrasp_discovery_server">
    <rtps>
      <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
      <builtin>
        <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>10.0.0.1</address><port>11811</port></udpv4></locator>
        </metatrafficUnicastLocatorList>
      </builtin>
    </rtps>
  </participant>
  <participant profile_name="vacgrasp_discovery_client" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <discoveryProtocol>CLIENT</discoveryProtocol>
          <discoveryServersList>
            <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
              <metatrafficUnicastLocatorList>
                <locator><udpv4><address>10.0.0.1</address><port>11811</port></udpv4></locator>
              </metatrafficUnicastLocatorList>
            </RemoteServer>
          </discoveryServersList>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <participant profile_name="vacgrasp_discovery_super_client">
    <rtps>
      <builtin>
        <discovery_config>
          <discoveryProtocol>SUPER_CLIENT</discoveryProtocol>
          <discoveryServersList>
            <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
              <metatrafficUnicastLocatorList>
                <locator><udpv4><address>10.0.0.1</address><port>11811</port></udpv4></locator>
              </metatrafficUnicastLocatorList>
            </RemoteServer>
          </discoveryServersList>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
