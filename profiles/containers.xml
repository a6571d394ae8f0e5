<?xml version="1.0" encoding="UTF-8"?>
<!--
  Profiles for participants on separate hosts that share no memory: the containers of
  docker/docker-compose.yml on their bridge network (and the network namespaces of
  tests/docker/test_compose_netns.py, which stand in for them here). UDPv4 only, unicast only.

  Discovery: every participant sends its announcements to the initial peers, the fixed addresses
  docker-compose.yml gives its services (simulator .10, agents .11-.14, recorder .20 on
  172.28.0.0/24). A locator with no address and no port (<locator/>) makes Fast DDS listen on
  the host's own addresses at the well-known ports and, being an explicit list, creates no
  multicast locator: no multicast traffic at all (Fast DDS 2.x, "Disabling multicast").
  Each container runs one participant (participant id 0), so the default range of four ports
  per peer address is enough.

  Receive buffers: at the default socket buffer (net.core.rmem_default, 208 KiB) the readers'
  sockets overflowed in a 35 s lockstep run (the kernel counts each datagram it drops as
  RcvbufErrors in /proc/net/snmp of the reader's namespace), and every drop of a reliable
  sample stalled the lockstep until the writer's next heartbeat. The descriptor asks for
  4 MiB; the kernel grants at most net.core.rmem_max (4 MiB on the machine this was measured
  on, 208 KiB on a stock Debian host: raise it there with sysctl net.core.rmem_max=4194304).
  Measured before and after in docs/containers.md.

  Sets:
    container_udp              lockstep (the compose default): reliable, no deadline, as
                               'reliable' in coop.xml.
    container_udp_best_effort  real time: best effort, newest sample only, as 'udp_loopback'
                               in coop.xml but with a 5 ms deadline on commands, which the
                               containers' real-time budgets were measured and sized with.
    container_ds               container_udp discovering through two discovery servers (no
                               peer list): docker/docker-compose.discovery-server.yml.
    container_ds_best_effort   real time through the same servers: container_ds's participant,
                               container_udp_best_effort's writers and readers.
    container_secure           container_udp with DDS Security, as 'secure_udp' in coop.xml:
                               docker/docker-compose.secure.yml mounts the security folder.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>coop_udp_hosts</transport_id>
      <type>UDPv4</type>
      <receiveBufferSize>4194304</receiveBufferSize>
    </transport_descriptor>
  </transport_descriptors>

  <!-- container_udp ======================================================================== -->
  <participant profile_name="container_udp">
    <rtps>
      <builtin>
        <metatrafficUnicastLocatorList><locator/></metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>172.28.0.10</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.11</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.12</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.13</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.14</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.20</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList><locator/></defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_hosts</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="container_udp.writer">
    <topic>
      <!-- The simulator runs up to depth / 2 steps ahead of the recorder (src/runtime/handshake.cpp,
           recorderWindow). -->
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <!-- A sample lost on the way is sent again once the writer's heartbeat has made the reader
         ask for it: 100 ms instead of Fast DDS's 3 s bounds the stall a loss costs the
         lockstep. -->
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local: see reliable.writer in coop.xml. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="container_udp.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- container_udp_best_effort ============================================================ -->
  <participant profile_name="container_udp_best_effort">
    <rtps>
      <builtin>
        <metatrafficUnicastLocatorList><locator/></metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>172.28.0.10</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.11</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.12</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.13</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.14</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.20</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList><locator/></defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_hosts</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <!-- A 2 ms latency budget on every topic, checked and counted by the runtime (the bridge
       between containers adds its own hops: no per-kind refinement). -->
  <data_writer profile_name="container_udp_best_effort.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="container_udp_best_effort.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- container_ds ========================================================================= -->
  <!-- container_udp with discovery through two discovery servers instead of initial peers: each
       participant is a CLIENT of both (fast-discovery-server -i 0 on 172.28.0.30 and -i 1 on
       172.28.0.31, docker/docker-compose.discovery-server.yml) and sends its announcements to
       them only; each server hands every client the others. Either server alone is enough, so
       losing one does not stop a run. Written as Fast DDS 3 reads it, plain locators; on Fast DDS
       2.9 the loader puts the n-th into a RemoteServer with the prefix fast-discovery-server
       gives server id n (include/coop/middleware/fastdds_compat.hpp). -->
  <participant profile_name="container_ds">
    <rtps>
      <builtin>
        <discovery_config>
          <discoveryProtocol>CLIENT</discoveryProtocol>
          <discoveryServersList>
            <locator><udpv4><address>172.28.0.30</address><port>11811</port></udpv4></locator>
            <locator><udpv4><address>172.28.0.31</address><port>11811</port></udpv4></locator>
          </discoveryServersList>
        </discovery_config>
        <metatrafficUnicastLocatorList><locator/></metatrafficUnicastLocatorList>
      </builtin>
      <defaultUnicastLocatorList><locator/></defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_hosts</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="container_ds.writer">
    <topic>
      <!-- The simulator runs up to depth / 2 steps ahead of the recorder (src/runtime/handshake.cpp,
           recorderWindow). -->
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <!-- A sample lost on the way is sent again once the writer's heartbeat has made the reader
         ask for it: 100 ms instead of Fast DDS's 3 s bounds the stall a loss costs the
         lockstep. -->
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local: see reliable.writer in coop.xml. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="container_ds.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- container_ds_best_effort ============================================================= -->
  <!-- Real time with discovery through the servers: the participant of container_ds, the QoS of
       container_udp_best_effort (Fast DDS profiles cannot name another profile as their base, so
       both are repeated here; tests/middleware/test_qos_profiles.cpp checks they stay equal). -->
  <participant profile_name="container_ds_best_effort">
    <rtps>
      <builtin>
        <discovery_config>
          <discoveryProtocol>CLIENT</discoveryProtocol>
          <discoveryServersList>
            <locator><udpv4><address>172.28.0.30</address><port>11811</port></udpv4></locator>
            <locator><udpv4><address>172.28.0.31</address><port>11811</port></udpv4></locator>
          </discoveryServersList>
        </discovery_config>
        <metatrafficUnicastLocatorList><locator/></metatrafficUnicastLocatorList>
      </builtin>
      <defaultUnicastLocatorList><locator/></defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_hosts</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="container_ds_best_effort.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="container_ds_best_effort.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- container_secure ===================================================================== -->
  <!-- container_udp with DDS Security: the built-in plugins PKI-DH (authentication),
       Access-Permissions (the signed governance and permissions) and AES-GCM-GMAC (encryption).
       The files differ per participant: the runtime adds them from the security folder
       (COOP_SECURITY_DIR, which docker-compose.secure.yml mounts) and the node's identity. -->
  <participant profile_name="container_secure">
    <rtps>
      <propertiesPolicy>
        <properties>
          <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
          <property>
            <name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value>
          </property>
          <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
          <!-- Fast DDS 3 gives a handshake up after 10 requests (about 14 s) and calls the peer
               unauthorized; the node restarts a handshake stalled for 15 s itself (handshake.hpp),
               so Fast DDS keeps asking until then. Fast DDS 2.9 has no such limit and ignores it. -->
          <property>
            <name>dds.sec.auth.builtin.PKI-DH.max_handshake_requests</name><value>1000</value>
          </property>
        </properties>
      </propertiesPolicy>
      <builtin>
        <metatrafficUnicastLocatorList><locator/></metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>172.28.0.10</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.11</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.12</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.13</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.14</address></udpv4></locator>
          <locator><udpv4><address>172.28.0.20</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList><locator/></defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_hosts</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="container_secure.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local: see reliable.writer in coop.xml. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <!-- Data sharing would hand samples over outside the security plugins: off. -->
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="container_secure.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>
</profiles>
