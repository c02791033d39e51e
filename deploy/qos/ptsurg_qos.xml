<?xml version="1.0" encoding="UTF-8" ?>
<!--
  ptsurg QoS profiles (Fast DDS 2.9): what is static about the topics.

  Reliability, history, durability, liveliness and transports live here.
  Deadline and lifespan of the timed loop topics do NOT: every service computes
  them at start-up from the scenario's delay model (services/common/timing_qos.hpp,
  design.md "The loop") and logs them. Do not add <deadline> or <lifespan> below.

  Participant profiles (the services' and the launcher's "profile" option):
    ptsurg_shm   single host: shared-memory transport only (default)
    ptsurg_udp   several hosts: UDPv4 (+ shared memory between processes of one
                 host); discovery by multicast, or unicast to the hosts given
                 with the "peer ADDR" option (see docs/deploy.md)
    ptsurg_test  CI: shared memory + UDPv4 bound to 127.0.0.1 only, unicast
                 discovery to 127.0.0.1; nothing leaves the host

  Endpoint profiles (chosen in code per topic, services/common/dds_participant.hpp):
    ptsurg_loop_writer / ptsurg_loop_reader      JointMeasurement, StateEstimate,
        ActuatorCommand, GroundTruth: reliable, transient-local (a reader that
        matches late still gets the first steps), 1 s of history at 1 kHz.
        Read by the loop's next stage only: the monitors read the taps.
        Tuned for the per-sample cost (docs/performance.md, "The DDS loop"):
        - no piggybacked HEARTBEAT: the history is always full (depth =
          max_samples), and Fast DDS then adds a HEARTBEAT to every DATA, which
          every reader answers; the periodic 50 ms heartbeat drives the ACKs
        - NACK suppression 5 ms: with 0 the writer's event thread wakes after
          every write; a NACK within 5 ms of a send waits for the next heartbeat
        - readers request no liveliness lease: a finite one re-arms the
          liveliness timer (two wake-ups of the event thread) on every sample
          received. Writers still offer AUTOMATIC liveliness; a lost service is
          detected by the heartbeat topic and the supervisor's timeouts
          (design.md "The loop"), not by DDS liveliness
    ptsurg_state_writer / ptsurg_state_reader    Heartbeat (keyed by service):
        reliable, transient-local, last sample per instance
    ptsurg_event_writer / ptsurg_event_reader    ReferenceCommand, FaultCommand,
        SafetyCommand: reliable, transient-local, last 100
    ptsurg_alarm_writer / ptsurg_alarm_reader    Alarm (keyed by alarm id):
        reliable, transient-local, last sample per alarm, up to 512 alarms: a
        console that joins late gets the current state of every alarm
    ptsurg_request_writer / ptsurg_request_reader  AlarmAck (operator requests):
        reliable, VOLATILE, so that a restarted supervisor is never replayed an
        old acknowledgement or RESUME
    ptsurg_tap_writer / ptsurg_tap_reader        the loop taps (idl/tap.idl:
        batches of 10 ms of one loop topic, for the supervisor and the recorder):
        reliable, transient-local, 100 batches (1 s at 1 kHz) of history: the
        depth the loop topics had when the monitors read them (a restarted
        supervisor is replayed no more than before; a monitor may fall 1 s behind)
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ptsurg_shm_transport</transport_id>
        <type>SHM</type>
        <!-- the Fast DDS default: loop samples are a few hundred bytes, and CI containers
             often have a 64 MB /dev/shm shared by parallel tests -->
        <segment_size>524288</segment_size>
        <!-- how long opening a port waits for its listener to answer before taking it
             for a dead one's (default 1000 ms): a service restarted after a kill
             reuses the killed participant's port, and every participant that sends to
             it re-checks it; 250 ms is ample for a live listener on this host -->
        <healthy_check_timeout_ms>250</healthy_check_timeout_ms>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>ptsurg_udp_transport</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>ptsurg_udp_loopback_transport</transport_id>
        <type>UDPv4</type>
        <!-- unicast discovery reaches participant ids 0..31 of each peer (default 4: a
             fifth participant of a domain would not be found by the initial peers) -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="ptsurg_shm">
      <rtps>
        <userTransports>
          <transport_id>ptsurg_shm_transport</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="ptsurg_udp">
      <rtps>
        <userTransports>
          <transport_id>ptsurg_shm_transport</transport_id>
          <transport_id>ptsurg_udp_transport</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>2</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="ptsurg_test">
      <rtps>
        <userTransports>
          <transport_id>ptsurg_shm_transport</transport_id>
          <transport_id>ptsurg_udp_loopback_transport</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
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

    <data_writer profile_name="ptsurg_loop_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>2</sec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>500000000</nanosec></announcement_period>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <!-- data sharing measured slower than the SHM transport here (more CPU and
             context switches per step, docs/performance.md) -->
        <data_sharing><kind>OFF</kind></data_sharing>
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
        <nackSupressionDuration><sec>0</sec><nanosec>5000000</nanosec></nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="ptsurg_loop_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <!-- no <liveliness>: an infinite requested lease (see the header) -->
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="ptsurg_tap_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>100</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>100</max_samples_per_instance>
          <allocated_samples>20</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>

    <data_reader profile_name="ptsurg_tap_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>100</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>100</max_samples_per_instance>
          <allocated_samples>20</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="ptsurg_state_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>32</max_samples>
          <max_instances>32</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ptsurg_state_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>64</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="ptsurg_event_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ptsurg_event_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="ptsurg_alarm_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>512</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ptsurg_alarm_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>512</max_samples>
          <max_instances>512</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="ptsurg_request_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ptsurg_request_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
