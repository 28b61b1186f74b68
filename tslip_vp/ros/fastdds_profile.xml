<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS settings of the tslip_vp processes (ros/common.py use_dds_profile; CONTRACT.md,
     "Peers that die"). Loaded only when FASTRTPS_DEFAULT_PROFILES_FILE and
     FASTDDS_DEFAULT_PROFILES_FILE are unset. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="tslip_vp_participant" is_default_profile="true">
    <rtps>
      <!-- user traffic over UDPv4 only: the shared-memory transport that rmw_fastrtps adds
           under ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST stays registered, but no endpoint of
           ours announces a shared-memory locator, so no process sends to one of ours over
           shared memory (a SIGKILLed peer's port held each survivor's send ~1 s: CONTRACT.md,
           "Shared memory, and a SIGKILLed peer"). No address: every interface, as Fast DDS's
           default locators, so a peer on another host reaches our readers (127.0.0.1 sent
           its data to its own loopback: test_ros_hosts). Port 0: Fast DDS's per-participant
           port -->
      <defaultUnicastLocatorList>
        <locator><udpv4/></locator>
      </defaultUnicastLocatorList>
      <builtin>
        <discovery_config>
          <!-- a participant that stops announcing itself (killed) leaves the graph after 2 s
               (Fast DDS's default: 20 s); announced every 0.5 s -->
          <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
          <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="tslip_vp_writer" is_default_profile="true">
    <!-- a finite liveliness lease turns off Fast DDS 2.14's writer-side content filtering:
         a writer's table of its readers' filters is changed by discovery without a lock
         while the writer evaluates it (eProsima/Fast-DDS#4878), so any node whose
         content-filtered reader of our topics came or went could crash the plant or the
         controller in publish (ci6, 2026-12-15). A filtered reader then evaluates its filter
         itself, in its own process. Long (1 h, AUTOMATIC: the participant asserts it every
         30 min, and every sample does): readers requesting the default infinite lease match
         and never track it, as before; one requesting a lease shorter than 1 h matches no
         writer of ours, as before (an offered lease must not exceed the requested one) -->
    <qos>
      <liveliness>
        <kind>AUTOMATIC</kind>
        <lease_duration><sec>3600</sec><nanosec>0</nanosec></lease_duration>
        <announcement_period><sec>1800</sec><nanosec>0</nanosec></announcement_period>
      </liveliness>
    </qos>
    <!-- a reliable writer asks for acknowledgements (and repairs a lost sample) every 0.1 s
         (default: 3 s), so the end-of-episode flush is short. A sample just sent is not sent
         again on a negative acknowledgement for 10 ms (default 0): with 0 every write wakes
         the event thread to end that window at once, two thread wake-ups per sample, about
         20-40 us of CPU per lockstep tick in each process (FIGURES.md, tick4) -->
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      <nackSupressionDuration><sec>0</sec><nanosec>10000000</nanosec></nackSupressionDuration>
    </times>
  </data_writer>
</profiles>
