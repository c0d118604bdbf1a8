<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS timing for a mission's processes on one machine (the launcher sets
     FASTRTPS_DEFAULT_PROFILES_FILE to this file unless it is set already).
     A warp window is a burst: each UAV writes tens of states at once, and a datagram lost in
     a full receive queue (the recorder's, most often) is only resent after the writer's next
     heartbeat. Fast DDS announces every 3 s by default; in 3 s the swarm flies hundreds of
     steps, past the writer's history of states (KEEP_LAST), and the lost state is gone for
     good: the bag had holes. Announcing every 50 ms and answering a NACK at once resends it
     while the writer still holds it. The QoS itself (reliability, durability, history) still
     comes from the nodes' code; this sets the timing only. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="mission_writer" is_default_profile="true">
    <times>
      <initialHeartbeatDelay><sec>0</sec><nanosec>5000000</nanosec></initialHeartbeatDelay>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
      <nackSupressionDuration><sec>0</sec><nanosec>0</nanosec></nackSupressionDuration>
    </times>
  </data_writer>
  <data_reader profile_name="mission_reader" is_default_profile="true">
    <times>
      <initialAcknackDelay><sec>0</sec><nanosec>5000000</nanosec></initialAcknackDelay>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
