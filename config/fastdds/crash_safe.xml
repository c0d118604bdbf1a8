<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS for a graph on one machine in which processes may be killed (the chaos mission,
     the fault tests): UDP on loopback only, no shared memory. A process SIGKILLed while it
     holds the lock of a Fast DDS shared-memory port leaves the lock held, and the next peer
     that writes to that port blocks on it for good (Fast DDS 2.14: the chaos mission's clock
     hung so, waiting in SharedMemManager::Port::regenerate_port, in 1 run of 5). Without shared
     memory no lock lives in a process that can die. Costs the swarm's state traffic time.
     rmw_fastrtps replaces the transports when ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and adds
     shared memory back), so processes that use this file run with SYSTEM_DEFAULT; this file
     keeps them on loopback (interface whitelist, unicast initial peers, no multicast).
     Timing as in mission.xml. Set by swarm_processes.crash_safe_env. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      <!-- participants on one machine: discovery announces to the first 32 ports -->
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="crash_safe_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <userTransports><transport_id>udp_loopback</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="crash_safe_writer" is_default_profile="true">
    <times>
      <initialHeartbeatDelay><sec>0</sec><nanosec>5000000</nanosec></initialHeartbeatDelay>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
      <nackSupressionDuration><sec>0</sec><nanosec>0</nanosec></nackSupressionDuration>
    </times>
  </data_writer>
  <data_reader profile_name="crash_safe_reader" is_default_profile="true">
    <times>
      <initialAcknackDelay><sec>0</sec><nanosec>5000000</nanosec></initialAcknackDelay>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
