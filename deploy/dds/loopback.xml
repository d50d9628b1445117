<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein / Fast DDS 2.9: single-host, loopback-only participant profile.

  Everything stays on this machine: UDPv4 restricted to 127.0.0.1 (no shared
  memory, see below), and NO multicast at all (neither discovery nor user data).

  How multicast is avoided (Fast DDS 2.9 "disabling multicast"):
    * metatrafficUnicastLocatorList is given explicitly, so Fast DDS does not
      create its default metatraffic locators (which include the SPDP
      multicast group 239.255.0.1); no metatrafficMulticastLocatorList is set;
    * initialPeersList is given explicitly, so SPDP announcements go to
      127.0.0.1 unicast instead of the default multicast initial peer;
    * no defaultMulticastLocatorList / endpoint multicast locators are set.
  Ports are not fixed: each participant takes the well-known unicast ports
  of the first free participant id (metatraffic 7410 + 250*domain + 2*pid,
  user data 7411 + 250*domain + 2*pid); the initial peer without a port
  makes Fast DDS announce to the ports of pids 0 .. maxInitialPeersRange-1.
  maxInitialPeersRange is 72: 64 UAV agents + the ground station + a few
  tools/monitors. Highest port used: 7411 + 250*domain + 2*71, so the domain
  id must be <= 231.

  Use:
    DomainParticipantFactory::get_instance()->load_XML_profiles_file(path);
    create_participant_with_profile(domain, "skein_participant");
  or export FASTRTPS_DEFAULT_PROFILES_FILE=deploy/dds/loopback.xml (the
  profile is the default one, so plain create_participant() also uses it).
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
        <maxInitialPeersRange>72</maxInitialPeersRange>
      </transport_descriptor>
      <!-- No SHM here: a process paused for longer than the SHM port health check (1 s),
           e.g. by SIGSTOP or a starved scheduler, is marked dead by its SHM peers and never
           hears from them again; reliable UDP on 127.0.0.1 recovers when it resumes. -->
    </transport_descriptors>

    <participant profile_name="skein_participant" is_default_profile="true">
      <rtps>
        <name>skein</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>skein_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <!-- Periodic participant announcement every 1 s (default 3 s).
                 Fast DDS 2.9 answers a newly discovered participant once; if
                 that answer arrives while the newcomer is still starting it
                 is lost and discovery waits for the next periodic
                 announcement (seen: 2.7 s stalls with the default). -->
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period>
                <nanosec>100000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
          <!-- Explicit unicast metatraffic locator on loopback (port left to
               the well-known per-participant-id port): no multicast
               metatraffic locator is created. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <!-- Announce only to 127.0.0.1 (ports of participant ids
               0 .. maxInitialPeersRange-1). -->
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
