<?xml version="1.0" encoding="UTF-8"?>
<!--
  astrodeck Fast DDS 2.9 QoS profiles. Loaded by astrodeck::dds::LoadQosProfiles (path from
  ASTRODECK_QOS_FILE or the built-in default). The topic -> profile map lives in
  services/common/include/astrodeck/dds/topics.hpp.

  Both sides of every topic are set explicitly: Fast DDS defaults differ between writers
  (RELIABLE, TRANSIENT_LOCAL) and readers (BEST_EFFORT, VOLATILE).

  Request/offer rules that these profiles keep: a reader's deadline must be >= the writer's,
  its durability <= the writer's, RELIABLE readers need RELIABLE writers.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <transport_descriptors>
      <!-- Shared memory for services on one host. The default 512 KiB segment holds less
           than one 1024x1024 MONO16 frame (2 MiB); 16 MiB holds the keep-last-2 history of
           raw frames plus the smaller topics in flight. -->
      <transport_descriptor>
        <transport_id>astrodeck_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>1024</port_queue_capacity>
      </transport_descriptor>
      <!-- UDP between hosts. A 2 MiB frame is ~32 fragments of 64 KB; socket buffers of
           4 MiB keep one frame in the kernel (the kernel caps them at net.core.rmem_max /
           wmem_max, which the deployment raises to at least this). -->
      <transport_descriptor>
        <transport_id>astrodeck_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Ship network: shared memory on the same host, UDPv4 with simple (multicast)
         discovery between hosts. -->
    <participant profile_name="astrodeck_participant">
      <rtps>
        <name>astrodeck</name>
        <userTransports>
          <transport_id>astrodeck_shm</transport_id>
          <transport_id>astrodeck_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Ship network without multicast: as astrodeck_participant, but participants find each
         other through Fast DDS discovery servers (`fast-discovery-server -i 0 -l IP -p 11811`,
         Debian's fastdds-tools) instead of multicast. The servers are not named here: each
         process takes them from ASTRODECK_DISCOVERY_SERVER=IP:PORT[;IP:PORT] (the k-th entry is
         the server of id k), so one file serves every ship. Data still flows peer to peer.
         Fast DDS 2.9 cannot combine discovery servers with DDS Security (2.10 can): the secure
         profiles use simple discovery. -->
    <participant profile_name="astrodeck_participant_ds">
      <rtps>
        <name>astrodeck_ds</name>
        <userTransports>
          <transport_id>astrodeck_shm</transport_id>
          <transport_id>astrodeck_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
            <!-- How often a client that has not reached its server yet asks again. -->
            <clientAnnouncementPeriod><sec>0</sec><nanosec>500000000</nanosec></clientAnnouncementPeriod>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- One host only (tests, CI, single-machine demos): shared memory is the only transport,
         so discovery and data never touch a network interface. -->
    <participant profile_name="astrodeck_participant_local">
      <rtps>
        <name>astrodeck_local</name>
        <userTransports>
          <transport_id>astrodeck_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Calibrations (InstallationCalibration, ReferenceAttitude): durable latest value per
         key, so a fusion service started after the calibration still receives it. -->
    <data_writer profile_name="calibration_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="calibration_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- Latest-value state (Weather, ServiceStatus): same QoS as calibrations, kept apart so
         either can change alone. Weather may update only every few minutes; a late joiner
         must not wait that long for refraction inputs. -->
    <data_writer profile_name="state_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><sec>1</sec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="state_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>5</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- Per-frame streams (StarObservations, SensorAttitude, ShipAttitude,
         RadarMountAttitude, ShipPosition): reliable, volatile (old attitudes are useless to
         a late joiner), a short history to ride out a slow reader at 10 Hz. -->
    <!-- Liveliness: stream and state writers assert it automatically every second with a
         3 s lease; readers request 5 s (a reader's lease must be >= the writer's). A service
         that dies or hangs is reported to its subscribers within 5 s
         (Reader::AliveWriterCount, LivelinessLostCount). -->
    <data_writer profile_name="stream_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><sec>1</sec></announcement_period>
        </liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="stream_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>5</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- Star observations (StarObservations, fusion's per-frame input): the stream QoS, and the
         writer offers a 1 s deadline so that fusion's deadline reader can match (cameras run
         at >= 1 Hz). Other readers (recorders, `astrodeck topics`) use stream_reader. -->
    <data_writer profile_name="observation_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><sec>1</sec></announcement_period>
        </liveliness>
        <deadline><period><sec>1</sec></period></deadline>
      </qos>
    </data_writer>
    <!-- Fusion: a head whose observations stop for 1 s is reported (missed-deadline count per
         head instance), and a sensor service that dies or hangs within the 5 s lease. -->
    <data_reader profile_name="observation_reader_deadline">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>5</sec></lease_duration>
        </liveliness>
        <deadline><period><sec>1</sec></period></deadline>
      </qos>
    </data_reader>

    <!-- Commands (CalibrationCommand): reliable and volatile, so a restarted sensor service
         never replays an old START. -->
    <data_writer profile_name="command_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="command_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- Raw images (1024x1024 MONO16 = 2 MiB): keep the newest 2 frames, so a slow reader
         skips frames instead of queueing them. Asynchronous publication keeps the camera
         loop from blocking while ~32 fragments go out. The type is bounded (data at most
         4 MiB, idl/sensor.idl), so Fast DDS uses fixed-size history buffers (PREALLOCATED:
         a bounded type turns PREALLOCATED_WITH_REALLOC into it) of the bound: a larger
         sample, or a DATA_FRAG announcing one, is dropped before anything is allocated for
         it. The resource limits keep the preallocation small: 2 buffers at start (8 MiB),
         at most max_samples. The writer offers a 1 s deadline (cameras run at >= 1 Hz) so
         that the deadline reader below can match; astrodeck::dds::Writer always installs a
         listener, which Fast DDS 2.9.1 needs for writers with a deadline. -->
    <data_writer profile_name="raw_image_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>16</max_samples>
          <max_instances>8</max_instances>
          <max_samples_per_instance>2</max_samples_per_instance>
          <allocated_samples>2</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>200000000</nanosec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>1</sec></period></deadline>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <!-- Recorders and viewers: no deadline. -->
    <data_reader profile_name="raw_image_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>16</max_samples>
          <max_instances>8</max_instances>
          <max_samples_per_instance>2</max_samples_per_instance>
          <allocated_samples>2</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <!-- Sensor services: a camera silent for 2 s is reported (missed-deadline count). Four
         frames deep: a slow frame (the first, a lost-in-space search) holds the service up to
         80 ms at 50 Hz without the frames behind it being overwritten unread. -->
    <data_reader profile_name="raw_image_reader_deadline">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>32</max_samples>
          <max_instances>8</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>2</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>2</sec></period></deadline>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

  </profiles>
</dds>
