<?xml version="1.0" encoding="UTF-8"?>
<!--
  Profiles for measurements only (docs/benchmarks.md, Benchmarks of the runtime): the reliable set of
  coop.xml with the deadline QoS that the lockstep profiles leave out, to show its cost with
  coop_bench_pingpong.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>coop_shm</transport_id>
      <type>SHM</type>
      <!-- 1 MiB segments: a few hundred samples of the largest message (about 1 kB). -->
      <segment_size>1048576</segment_size>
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

  <!-- reliable_with_deadline ============================================================================= -->
  <participant profile_name="reliable_with_deadline">
    <rtps>
      <userTransports>
        <transport_id>coop_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="reliable_with_deadline.writer">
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
      <!-- reliable plus a 5 ms deadline, as the real-time sets have. -->
      <reliability><kind>RELIABLE</kind></reliability>
      <!-- Transient local: see reliable.writer in coop.xml. -->
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_writer>
  <data_reader profile_name="reliable_with_deadline.reader">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>128</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
      <data_sharing><kind>OFF</kind></data_sharing>
    </qos>
  </data_reader>

</profiles>
