<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein / Fast DDS 2.9: several machines, discovery by UNICAST initial peers (no multicast at all).

  For a network that does not carry multicast (Wi-Fi, some switches, cloud VPCs). Every process
  announces itself to each address of <initialPeersList>: list EVERY host of the fleet (the ground
  station's and each agent host's; a host's own address may stay in the list, so one file serves
  all hosts). A locator without a <port> stands for the well-known metatraffic ports of
  participant ids 0 .. maxInitialPeersRange-1 on that address (7410 + 250*domain + 2*pid), so
  maxInitialPeersRange must be >= the number of Skein processes on the busiest host (16 here).

  UDPv4 only, no shared memory: the processes of one host talk over its loopback, those of two
  hosts over the network. (Fast DDS 2.9's SHM transport would also join processes that share
  /dev/shm but not a network stack, e.g. network namespaces: a test of "several hosts" over SHM
  proves nothing.) No multicast: the metatraffic unicast locator is given explicitly (port left to
  the participant id), so no multicast metatraffic locator is made, and the initial peers replace
  Fast DDS's multicast default.

  The addresses below are those of deploy/hosts.sh's test bed with its default `net 77` and four
  hosts (10.77.77.1 .. 10.77.77.4): put your hosts' addresses there, and only those of hosts that
  are up: announcements to an address nobody answers (no ARP reply) slow discovery down (measured
  on the test bed: 4 such addresses beside the 4 live ones took start-up from 2.6 s to 9.6 s).

  Use: skein-ground and skein-agent with this file as their dds option (on every host).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>skein_udp_hosts</transport_id>
        <type>UDPv4</type>
        <!-- 4 MB socket buffers: see hosts-discovery-server.xml. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="skein_participant" is_default_profile="true">
      <rtps>
        <name>skein</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>skein_udp_hosts</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <initialAnnouncements>
              <count>5</count>
              <period>
                <nanosec>100000000</nanosec>
              </period>
            </initialAnnouncements>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Unicast metatraffic on every interface of this host (no address: all of them),
               and no multicast metatraffic locator. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4/>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.77.77.1</address></udpv4></locator>
            <locator><udpv4><address>10.77.77.2</address></udpv4></locator>
            <locator><udpv4><address>10.77.77.3</address></udpv4></locator>
            <locator><udpv4><address>10.77.77.4</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
