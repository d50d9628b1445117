<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein / Fast DDS 2.9: several machines on one LAN.

  UDPv4 on every interface (no whitelist) plus shared memory for agents on
  the same host. Discovery is the standard SIMPLE protocol: SPDP multicast
  on 239.255.0.1:(7400 + 250*domain), so on a LAN where multicast works no
  further configuration is needed.

  Initial peers (multicast blocked, e.g. Wi-Fi or some switches):
    Add an <initialPeersList> inside <builtin> (see the commented block
    below) with one <locator> per remote machine. Without a <port> Fast DDS
    announces to the well-known unicast metatraffic ports of participant ids
    0 .. maxInitialPeersRange-1 on that address (7410 + 250*domain + 2*pid),
    so maxInitialPeersRange must be >= the number of Skein processes on the
    busiest machine. Note that a user-defined initialPeersList REPLACES the
    default multicast initial peer; to keep multicast discovery as well, also
    list 239.255.0.1 with port 7400 + 250*domain (e.g. 26650 for domain 77).
    Include 127.0.0.1 too if several participants share a host.

  To restrict to one NIC, add to the UDPv4 descriptor:
    <interfaceWhiteList><address>192.168.1.10</address></interfaceWhiteList>
  (Fast DDS 2.9 whitelists by address; 127.0.0.1 is then excluded unless
  listed.)

  Use:
    DomainParticipantFactory::get_instance()->load_XML_profiles_file(path);
    create_participant_with_profile(domain, "skein_participant");
  or FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/lan.xml (default profile).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>skein_udp_lan</transport_id>
        <type>UDPv4</type>
        <!-- 4 MB socket buffers: see hosts-discovery-server.xml. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Only used for port-less initial peers (see above). -->
        <maxInitialPeersRange>72</maxInitialPeersRange>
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
          <transport_id>skein_udp_lan</transport_id>
        </userTransports>
        <!-- Lockstep ticks to a multicast group (Participant::reader, readerMulticastGroups):
             the ground station sends each tick once to the group, not once per agent; the
             agents' ACKNACKs stay unicast. Group 239.255.0.2, port 7401 + 250 * domain. -->
        <propertiesPolicy>
          <properties>
            <property>
              <name>skein.multicast.tick</name>
              <value>239.255.0.2</value>
            </property>
          </properties>
        </propertiesPolicy>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- Several quick announcements so a late peer is found fast. -->
            <initialAnnouncements>
              <count>5</count>
              <period>
                <nanosec>100000000</nanosec>
              </period>
            </initialAnnouncements>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <!-- 1 s instead of the 3 s default: a lost first reply to a
                 newcomer then costs at most ~1 s of discovery time. -->
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!--
          <initialPeersList>
            <locator>
              <udpv4>
                <address>192.168.1.11</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>192.168.1.12</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>239.255.0.1</address>
                <port>26650</port>
              </udpv4>
            </locator>
          </initialPeersList>
          -->
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
