<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein / Fast DDS 2.9: Discovery Server CLIENT profile (no multicast).

  Start the server first (fastdds-tools):
      fastdds discovery -i 0 -l 127.0.0.1 -p 11811
  Server id 0 has the GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41
  (id N: the 3rd byte is N in hex, e.g. -i 1 -> 44.53.01.5f...).

  Every Skein process is a CLIENT: it sends discovery data only to the
  server, and gets from it the locators of the other participants; user
  data then flows directly between participants (SHM on one host, UDP
  otherwise).

  Pointing it elsewhere:
    * server on another machine: run it there with `-l <its IP>` and put that
      address in RemoteServer/metatrafficUnicastLocatorList below; remove
      the interfaceWhiteList (or whitelist this machine's LAN address)
      and the 127.0.0.1 metatrafficUnicastLocatorList of the client,
      otherwise the server cannot reach the client;
    * other port: change both `-p` and <port>;
    * redundant servers: add more <RemoteServer> elements (server ids 1,
      2, ... with their prefixes);
    * alternative without this file: keep a SIMPLE profile (lan.xml) and
      set ROS_DISCOVERY_SERVER=IP:PORT[;IP:PORT]; Fast DDS then turns the
      SIMPLE participants into clients of those servers (server id = index
      in the list).

  Use:
    DomainParticipantFactory::get_instance()->load_XML_profiles_file(path);
    create_participant_with_profile(domain, "skein_participant");
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>skein_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>skein_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="skein_participant" is_default_profile="true">
      <rtps>
        <name>skein</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>skein_shm</transport_id>
          <transport_id>skein_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <!-- How often a client pings a server it has not heard from. -->
            <clientAnnouncementPeriod>
              <nanosec>250000000</nanosec>
            </clientAnnouncementPeriod>
          </discovery_config>
          <!-- The client's own discovery locator: loopback unicast only. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
