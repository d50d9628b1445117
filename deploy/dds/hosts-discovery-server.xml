<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein / Fast DDS 2.9: several machines, discovery through a DISCOVERY SERVER on a host of its
  own (no multicast discovery; the lockstep ticks go to a multicast group, see propertiesPolicy
  below: delete it where the LAN carries no multicast, and every tick goes unicast to each agent).

  Start the server first, on its host (fastdds-tools), listening on that host's address:
      fast-discovery-server -i 0 -l 10.77.77.5 -p 11811
  Server id 0 has the GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41 (id N: 3rd byte N in hex).

  Every Skein process, on every host, is a CLIENT of it with this same file: it sends its
  discovery data only to the server and learns the other participants' locators from it; user
  data then flows directly between the participants over UDP (the server carries none). Unlike
  initial peers (hosts-peers.xml) no process needs to know any address but the server's, and
  discovery traffic grows with N rather than N^2; but the server is a single point of failure for
  discovery (a run that is under way keeps flying without it; redundant servers: more
  <RemoteServer> elements, ids 1, 2, ...).

  UDPv4 only, no shared memory (see hosts-peers.xml: SHM would also join network namespaces that
  share /dev/shm). The address is that of deploy/hosts.sh's test bed with its default `net 77`,
  host h5: put your server's address there (and in the server's -l).

  Use: skein-ground and skein-agent with this file as their dds option (on every host).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>skein_udp_hosts</transport_id>
        <type>UDPv4</type>
        <!-- 4 MB socket buffers (the kernel's default is 208 kB): a step's telemetry of 100
             agents arrives at the ground station at once, and what its socket cannot hold is
             dropped and repaired only by the next heartbeat, 100 ms later (measured over the
             namespace hosts: 100 agents 62-71 s without, 38 s with). Linux grants at most
             net.core.rmem_max / wmem_max (deploy/systemd/90-skein-udp.conf; skein-agent and
             skein-ground warn when it is lower). -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="skein_participant" is_default_profile="true">
      <rtps>
        <name>skein</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>skein_udp_hosts</transport_id>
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
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>10.77.77.5</address>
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
          <!-- The client's own discovery locator: unicast on every interface of its host (no
               address: all of them), no multicast. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4/>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
