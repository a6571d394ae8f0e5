<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 profiles of coop-dds. A profile set NAME is three profiles: the participant NAME,
  the data writer NAME.writer and the data reader NAME.reader; every participant of a run uses
  one set, chosen by name on the command line (the file itself by the profiles option or the
  FASTRTPS_DEFAULT_PROFILES_FILE variable).

  Sets:
    shm_best_effort  shared memory only (the transport, no data sharing), best effort, newest
                     sample only, no deadline: lowest latency and fewest wake-ups. The default
                     for real-time runs.
    reliable         shared memory only, reliable, a short history, no deadline: nothing is lost.
                     The default for lockstep runs, which must see every sample; there the step
                     timeout, not a deadline, notices a silent publisher.
    lockstep_best_effort  reliable without acknowledgements: the fastest lockstep; a lost sample
                     stops the run with an error instead of being resent.
    strict_deadline  shm_best_effort with a deadline of 1.5 control periods, so one late sample
                     counts as a missed deadline: the deadline QoS's set.
    udp_loopback     UDPv4 only, bound to 127.0.0.1 with unicast discovery (no multicast), best
                     effort: shm_best_effort for participants that share no memory on this
                     machine (network namespaces use docker/ profiles with their own addresses).
    udp_reliable     udp_loopback made reliable with the lockstep history: lockstep over UDP.
    secure           reliable with DDS Security (authentication, access control, encryption of
                     every topic): the files come from the security folder (docs/security.md).
    secure_udp       udp_reliable with DDS Security.

  A set may refine one kind of topic: NAME.<kind>.writer / NAME.<kind>.reader, where <kind> is
  the last part of the topic name (state, external_wrench, desired, reference, command, status,
  progress, ready); topics without one use NAME.writer / NAME.reader.

  Deadlines are for the 1 kHz control topics: writers offer no more than readers request.
  Latency budgets (the real-time sets): half a control period on the state and command links,
  which a step must cross both ways within its period; two periods on every other topic, taken
  a period later at most. Fast DDS 2.9 only carries the budget (other vendors' tools see it);
  the runtime checks every sample's age against it and counts the violations per topic kind
  (summary.json, "middleware").
  Discovery of all sets stays on this machine: shared memory, or loopback unicast.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>coop_shm</transport_id>
      <type>SHM</type>
      <!-- Lockstep lets the simulator run 64 steps (half the history depth) ahead of the
           recorder, whose receive thread may fall that far behind: about 10 samples a step
           reach it, up to 1.5 kB each. 4 MiB segments and 2048-descriptor port queues hold
           that three times over. With 1 MiB segments, the default 512-descriptor queues and
           a 256-step lead, a best-effort run lost a sample (scripts/bench_dds.py). -->
      <segment_size>4194304</segment_size>
      <port_queue_capacity>2048</port_queue_capacity>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>coop_udp_loopback</transport_id>
      <type>UDPv4</type>
      <!-- Unicast discovery probes participant ids 0 .. 31 on 127.0.0.1: room for every
           participant of a run, also when several share one process. -->
      <maxInitialPeersRange>32</maxInitialPeersRange>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>

  <!-- shm_best_effort ====================================================================== -->
  <participant profile_name="shm_best_effort">
    <rtps>
      <userTransports>
        <transport_id>coop_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="shm_best_effort.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="shm_best_effort.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>
  <!-- The two links of the loop, state and command, have a latency budget of half a period.
       No link carries a deadline: every sample re-arms its deadline timer on both ends, a
       wake-up of each participant's event thread that the loop does not wait on. The command
       link's deadline cost the simulator 3 wake-ups and 50-90 us a period, and each agent one
       and 20-30 us (docs/benchmarks.md, Cost of a period); the simulator counts each agent's
       late commands itself, and an agent finds a silent simulator by its own step timeout.
       strict_deadline is the set with deadlines.
       No topic uses data sharing: it gives every reader a listener thread of its own, which
       woke about twice for each sample, so the simulator woke 7.2 times a period for three
       commands. The shared-memory transport's one receive thread takes every agent's command:
       4.2-5.2 wake-ups a period, 0.81-0.96x the CPU, no sample lost where data sharing lost
       25-85 a 15 s run (docs/benchmarks.md, Cost of a period). -->
  <data_writer profile_name="shm_best_effort.state.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="shm_best_effort.state.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>
  <data_writer profile_name="shm_best_effort.command.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="shm_best_effort.command.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- reliable ============================================================================= -->
  <participant profile_name="reliable">
    <rtps>
      <userTransports>
        <transport_id>coop_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="reliable.writer">
    <topic>
      <!-- The simulator runs up to depth / 2 steps ahead of the recorder (src/runtime/handshake.cpp,
           recorderWindow): the histories hold that window on every recorded topic. -->
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <!-- A sample lost on the way is sent again once the writer's heartbeat has made the reader
         ask for it: 100 ms instead of Fast DDS's 3 s bounds the stall a loss costs the lockstep
         (a lockstep run shorter than 3 s took 3 s with the default: docs/benchmarks.md). -->
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
    <qos>
      <!-- No deadline QoS: lockstep runs faster than real time, so a deadline in seconds means
           nothing there, and re-arming its timer on every sample costs about 47 us per hop on
           this VM (docs/benchmarks.md). A silent publisher is named by the lockstep step
           timeout instead, per agent and step. Data sharing off: with a process per participant
           the lockstep ran at 0.8x real time with it and 1.3x over the shared-memory transport
           (scripts/bench_dds.py, docs/benchmarks.md). -->
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local, the readers volatile: a reader that matches late still gets none of
           the history (Fast DDS sends it a gap), but a writer no longer drops acknowledged
           samples while it unmatches a reader. In Fast DDS 2.9.1 that drop can deadlock the
           writer against its resend thread (docs/runtime.md, Design notes); Fast DDS 3 has the
           fix and would do as well with volatile, but one file serves both versions. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="reliable.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- lockstep_best_effort ============================================================================ -->
  <participant profile_name="lockstep_best_effort">
    <rtps>
      <userTransports>
        <transport_id>coop_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="lockstep_best_effort.writer">
    <topic>
      <!-- The simulator runs up to depth / 2 steps ahead of the recorder (src/runtime/handshake.cpp,
           recorderWindow): the histories hold that window on every recorded topic. -->
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <!-- As reliable, without the acknowledgements: the fastest lockstep. Every lockstep read
           checks the step number, so a lost sample stops the run with an error naming the
           topic and step; it never changes a number silently. -->
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="lockstep_best_effort.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- strict_deadline ====================================================================== -->
  <participant profile_name="strict_deadline">
    <rtps>
      <userTransports>
        <transport_id>coop_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="strict_deadline.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <!-- 1.5 control periods: a single late or lost sample is a missed deadline. -->
      <deadline><period><sec>0</sec><nanosec>1500000</nanosec></period></deadline>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="strict_deadline.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>1500000</nanosec></period></deadline>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- udp_loopback ========================================================================= -->
  <participant profile_name="udp_loopback">
    <rtps>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
      </defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="udp_loopback.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="udp_loopback.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>2000000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>
  <!-- As in shm_best_effort, the state and command links carry a latency budget and no link a
       deadline. Best effort: the real-time loop holds, then replaces, a lost sample
       anyway, and reliable delivery costs the simulator and the recorder more CPU a period;
       udp_reliable holds the loop too (docs/benchmarks.md, Cost of a period). -->
  <data_writer profile_name="udp_loopback.state.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="udp_loopback.state.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>
  <data_writer profile_name="udp_loopback.command.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="udp_loopback.command.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <latencyBudget><duration><sec>0</sec><nanosec>500000</nanosec></duration></latencyBudget>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- udp_reliable ========================================================================= -->
  <participant profile_name="udp_reliable">
    <rtps>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
      </defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <!-- Lockstep over UDP: nothing lost, the recorder's window in the history (as reliable). -->
  <data_writer profile_name="udp_reliable.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <!-- A sample lost on the way is sent again once the writer's heartbeat has made the reader
         ask for it: 100 ms instead of Fast DDS's 3 s bounds the stall a loss costs the lockstep
         (a lockstep run shorter than 3 s took 3 s with the default: docs/benchmarks.md). -->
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
  <data_reader profile_name="udp_reliable.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- secure ============================================================================== -->
  <!-- reliable (shared memory, the lockstep history) with DDS Security. -->
  <participant profile_name="secure">
    <rtps>
      <!-- The built-in plugins: PKI-DH authentication, access control by the signed governance
           and permissions, AES-GCM encryption. The files differ per participant: the runtime
           adds them from the security folder and the node's identity (security.hpp). -->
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
      <userTransports>
        <transport_id>coop_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="secure.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <!-- A sample lost on the way is sent again once the writer's heartbeat has made the reader
         ask for it: 100 ms instead of Fast DDS's 3 s bounds the stall a loss costs the lockstep
         (a lockstep run shorter than 3 s took 3 s with the default: docs/benchmarks.md). -->
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
    <qos>
      <!-- Data sharing would hand samples over outside the security plugins: off. -->
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local: see reliable.writer in coop.xml. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="secure.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

  <!-- secure_udp ========================================================================== -->
  <!-- udp_reliable (UDPv4 on 127.0.0.1, unicast discovery) with DDS Security. -->
  <participant profile_name="secure_udp">
    <rtps>
      <!-- The built-in plugins: PKI-DH authentication, access control by the signed governance
           and permissions, AES-GCM encryption. The files differ per participant: the runtime
           adds them from the security folder and the node's identity (security.hpp). -->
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
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
      </defaultUnicastLocatorList>
      <userTransports>
        <transport_id>coop_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="secure_udp.writer">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <!-- A sample lost on the way is sent again once the writer's heartbeat has made the reader
         ask for it: 100 ms instead of Fast DDS's 3 s bounds the stall a loss costs the lockstep
         (a lockstep run shorter than 3 s took 3 s with the default: docs/benchmarks.md). -->
    <times>
      <heartbeat_period><sec>0</sec><nanosec>100000000</nanosec></heartbeat_period>
    </times>
    <qos>
      <!-- Data sharing would hand samples over outside the security plugins: off. -->
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local: see reliable.writer in coop.xml. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="secure_udp.reader">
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
