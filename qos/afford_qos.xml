<?xml version="1.0" encoding="UTF-8" ?>
<!--
  afford's Fast DDS 2.9 profiles (DESIGN.md, "Topics").

  Participant profiles (transport variants), chosen with the transport option of every tool:
    shm_udp           default: shared memory between processes of one host, UDPv4 otherwise
    loopback          UDPv4 on 127.0.0.1 only; nothing leaves the host, no shared memory
    cross_host        UDPv4 only, unicast discovery to the peers in AFFORD_PEERS="ip[:port],..."
    discovery_client  client of the discovery servers in ROS_DISCOVERY_SERVER="ip:port;...",
                      else of one at 127.0.0.1:11811
                      (`fastdds discovery -i 0 -l 127.0.0.1 -p 11811`); UDPv4 only
    realtime          shared memory only, one host (the real-time profile, below)
    secure            UDPv4 with DDS Security: authentication, access control, encryption;
                      needs a keystore (launch_scripts/security.sh, --keystore); no shared
                      memory (Fast DDS 2.9 makes its segments world-readable)

  Endpoint profiles (one data_writer and one data_reader each):
    sensor_stream  best effort, keep last 5, volatile       (ROS 2's sensor-data profile)
    state          reliable, keep last 1, transient local   (late joiners get the latest result)
    command        reliable, keep all, volatile             (no accepted request is lost)
    status         best effort, keep last 1, volatile, liveliness lease 3 s

  The real-time profile (the realtime flag of every tool, or `realtime: true` in a
  component's YAML) uses the participant profile `realtime` (shared memory only: no UDP stack on
  the data path; one host) and, for every endpoint, `realtime.<profile>` in place of <profile>:
    realtime.sensor_stream  as sensor_stream, plus a 200 ms deadline (a 10-30 Hz camera missing
                            2-6 frames in a row) and MANUAL_BY_TOPIC liveliness with a 1 s lease
                            (the stream is alive while it publishes)
    realtime.state          as state, plus a 2 s deadline and AUTOMATIC liveliness, lease 2 s
                            (the publishing process is alive)
    realtime.command        as command, plus AUTOMATIC liveliness, lease 2 s; no deadline
                            (commands are sporadic); history bounded to 1000 requests
    realtime.status         as status, plus a 3 s deadline
  and a preallocated history: allocated_samples = depth, so the payload pool exists before the
  first sample (PREALLOCATED_WITH_REALLOC: a sample larger than the first estimate grows its
  slot once; a strict PREALLOCATED pool would need bounded sequences, and a cloud is megabytes).
  Missed deadlines and lost liveliness are counted per endpoint and reported in every
  component's ComponentStatus (counters deadlines_missed, liveliness_lost, and per topic).
  A ROS 2 peer matches these endpoints only if its QoS asks no more than they offer (a reader
  without deadline and liveliness matches; a reader of a realtime.* reader needs a writer with
  a deadline <= 200 ms, as rclcpp's QoS can set).

  Every policy is set explicitly: Fast DDS 2.9's own defaults differ from ROS 2's.
  Load it with FASTRTPS_DEFAULT_PROFILES_FILE or AFFORD_QOS_FILE (the afford tools do).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>afford_shm</transport_id>
        <type>SHM</type>
        <!-- A 640x480 cloud with colour and labels is 6 MB; the default 512 KB segment would
             hold a fraction of one sample and drop most best-effort frames. -->
        <segment_size>33554432</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>afford_udp</transport_id>
        <type>UDPv4</type>
        <!-- Clouds are megabytes: larger socket buffers cut fragment loss (capped by
             net.core.wmem_max / rmem_max). -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>afford_udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Participant ids count up per process: with the default 4, the fifth participant one
             process creates (tests, afford_pipeline) is never found by unicast discovery. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="shm_udp" is_default_profile="true">
      <rtps>
        <name>afford</name>
        <userTransports>
          <transport_id>afford_shm</transport_id>
          <transport_id>afford_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <participant profile_name="loopback">
      <rtps>
        <name>afford</name>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>afford_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <participant profile_name="cross_host">
      <rtps>
        <name>afford</name>
        <userTransports>
          <transport_id>afford_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <participant profile_name="discovery_client">
      <rtps>
        <name>afford</name>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- The GUID prefix `fastdds discovery -i 0` uses. -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
        <!-- UDPv4 only: a client's peers are usually on other hosts (and network namespaces
             on one machine share /dev/shm, which would hide the network from a test). -->
        <userTransports>
          <transport_id>afford_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- realtime: shared memory only (one host); discovery runs over shared memory as well. -->
    <participant profile_name="realtime">
      <rtps>
        <name>afford</name>
        <userTransports>
          <transport_id>afford_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- secure: shm_udp with DDS Security (authentication builtin.PKI-DH, access control
         builtin.Access-Permissions, cryptography builtin.AES-GCM-GMAC). The six files of an
         enclave (identity CA, certificate, private key, permissions CA, governance, permissions)
         are added per participant from its keystore and enclave (--keystore/--enclave or
         ROS_SECURITY_KEYSTORE/ROS_SECURITY_ENCLAVE; launch_scripts/security.sh makes them),
         as rmw_fastrtps does for ROS 2. -->
    <!-- secure: UDPv4 only. Fast DDS 2.9 creates its shared-memory segments world-readable
         (0644, whatever the umask) and a secured run's segments hold its handshake messages;
         over UDP nothing is left in /dev/shm. The afford runtime wraps this profile's UDP
         transport in a guard that drops unauthenticated participant removals (removal_guard.hpp). -->
    <participant profile_name="secure">
      <rtps>
        <name>afford</name>
        <userTransports>
          <transport_id>afford_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <propertiesPolicy>
          <properties>
            <property>
              <name>dds.sec.auth.plugin</name>
              <value>builtin.PKI-DH</value>
            </property>
            <property>
              <name>dds.sec.access.plugin</name>
              <value>builtin.Access-Permissions</value>
            </property>
            <property>
              <name>dds.sec.crypto.plugin</name>
              <value>builtin.AES-GCM-GMAC</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>

    <!-- sensor_stream: ROS 2's rmw_qos_profile_sensor_data. -->
    <data_writer profile_name="sensor_stream">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>5</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- Large samples are fragmented in Fast DDS's own thread, so write() never blocks
             the producer on the network. -->
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sensor_stream">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>5</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- state: the latest result, re-delivered to late joiners. -->
    <data_writer profile_name="state">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="state">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- command: every accepted request arrives. -->
    <data_writer profile_name="command">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="command">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- tf and tf_static: ROS 2's /tf and /tf_static QoS (tf2_ros): the robot's transforms. -->
    <data_writer profile_name="tf">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="tf">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="tf_static">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="tf_static">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- service and action_status: ROS 2's QoS of services (rmw_qos_profile_services_default:
         the rq/.../rr/... request and reply topics, also an action's feedback topic, whose
         default QoS is the same) and of an action's status topic
         (rcl_action_qos_profile_status_default). -->
    <data_writer profile_name="service">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>10</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="service">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>10</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="action_status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="action_status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- status: heartbeats; a component silent for 3 s is reported not alive. -->
    <data_writer profile_name="status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>3</sec>
          </lease_duration>
          <announcement_period>
            <sec>1</sec>
          </announcement_period>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>3</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- The real-time variants (see the header). -->
    <data_writer profile_name="realtime.sensor_stream">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>5</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>5</max_samples>
          <allocated_samples>5</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>200000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>333333333</nanosec>
          </announcement_period>
        </liveliness>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_writer profile_name="realtime.state">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <deadline>
          <period>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>666666666</nanosec>
          </announcement_period>
        </liveliness>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_writer profile_name="realtime.command">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>666666666</nanosec>
          </announcement_period>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_writer profile_name="realtime.status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>3</sec>
            <nanosec>0</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>3</sec>
          </lease_duration>
          <announcement_period>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </announcement_period>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="realtime.sensor_stream">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>5</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>5</max_samples>
          <allocated_samples>5</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>200000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_reader profile_name="realtime.state">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <deadline>
          <period>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_reader profile_name="realtime.command">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_reader profile_name="realtime.status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>3</sec>
            <nanosec>0</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>3</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- realtime.tf, realtime.tf_static: the robot's transforms keep ROS 2's QoS (no deadline: a
         robot's /tf rate is its own). -->
    <data_writer profile_name="realtime.tf">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="realtime.tf">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="realtime.tf_static">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="realtime.tf_static">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <!-- realtime.service, realtime.action_status: a controller's action keeps ROS 2's QoS. -->
    <data_writer profile_name="realtime.service">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>10</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="realtime.service">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>10</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="realtime.action_status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="realtime.action_status">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
