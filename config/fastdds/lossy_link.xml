<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS timing for hosts joined by a lossy, slow link (a radio between ground stations,
     the fault tests' emulated link): reliable writers announce what they sent every 50 ms
     instead of every 3 s, and answer a reader's NACK at once, so a lost datagram costs about
     one heartbeat, not seconds of a lock-stepped swarm waiting. The QoS the nodes choose
     (reliability, durability, history) still comes from their code; this sets the timing
     and the transport.
     Use: export FASTRTPS_DEFAULT_PROFILES_FILE=config/fastdds/lossy_link.xml on every host. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!-- UDP only, and no datagram larger than one Ethernet frame: a 64 KB datagram is ~45 IP
       fragments, and with 10 % frame loss almost none arrives whole however often it is
       resent (the terrain server's layers never reached a planner); frame-sized datagrams
       are resent one by one. -->
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>udp_frame</transport_id>
      <type>UDPv4</type>
      <maxMessageSize>1400</maxMessageSize>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="lossy_link_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>udp_frame</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="lossy_link_writer" is_default_profile="true">
    <times>
      <initialHeartbeatDelay><sec>0</sec><nanosec>5000000</nanosec></initialHeartbeatDelay>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
      <nackSupressionDuration><sec>0</sec><nanosec>0</nanosec></nackSupressionDuration>
    </times>
  </data_writer>
  <data_reader profile_name="lossy_link_reader" is_default_profile="true">
    <times>
      <initialAcknackDelay><sec>0</sec><nanosec>5000000</nanosec></initialAcknackDelay>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
