<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pivot mesh default Fast DDS profiles: one machine, shared memory + UDP loopback/LAN.
  Data sharing (zero-copy delivery) is off everywhere: with Fast DDS 2.9 a reader that
  joined a running data-sharing writer sometimes stopped receiving after one history's worth
  of samples (seen here in record/replay tests), and the shared-memory transport is fast
  enough for 1 KB messages at 200 Hz.
  Every service loads this file unless given another with profile (flag or PIVOT_PROFILE).
  Entities are created from the named profiles below; see docs/ARCHITECTURE.md for which
  topic uses which profile.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="pivot.participant" is_default_profile="true">
      <rtps>
        <name>pivot</name>
        <builtin>
          <discovery_config>
            <!-- A SIGKILLed process is forgotten after 3 s; heartbeats notice it sooner. -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- 200 Hz robot state and joint commands. Reliable: lockstep advances on every
         command, so a lost sample would stall the mesh. Small depth: only fresh data matters. -->
    <data_writer profile_name="pivot.stream">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
    </data_writer>
    <data_reader profile_name="pivot.stream">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- Heartbeats: 4 Hz, keyed by (name, host, pid). Automatic liveliness with a 1 s lease
         and a 0.75 s deadline so a silent peer is reported well within 2 s. -->
    <data_writer profile_name="pivot.heartbeat">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- A replay writes every recorded process's heartbeat through one writer. -->
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>750000000</nanosec></period></deadline>
      </qos>
    </data_writer>
    <data_reader profile_name="pivot.heartbeat">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- One instance per process (name, host, pid): Fast DDS's default of 10 instances
             left the 11th process of a mesh unheard. -->
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
        <deadline><period><sec>0</sec><nanosec>750000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- Events that must all arrive: goals, cancels, e-stop. -->
    <data_writer profile_name="pivot.event">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <!-- Keyed topics (one instance per goal id): Fast DDS's default of 10 instances
             silently refuses the 11th goal of a long-lived writer or reader. Fast DDS needs
             max_samples >= max_instances * max_samples_per_instance. -->
        <resourceLimitsQos>
          <max_samples>65536</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="pivot.event">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <!-- Keyed topics (one instance per goal id): Fast DDS's default of 10 instances
             silently refuses the 11th goal of a long-lived writer or reader. Fast DDS needs
             max_samples >= max_instances * max_samples_per_instance. -->
        <resourceLimitsQos>
          <max_samples>65536</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- Latched state (goal states, configuration): late joiners get the last sample per key. -->
    <data_writer profile_name="pivot.latched">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- Keyed topics (one instance per goal id): Fast DDS's default of 10 instances
             silently refuses the 11th goal of a long-lived writer or reader. Fast DDS needs
             max_samples >= max_instances * max_samples_per_instance. -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>4096</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="pivot.latched">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <!-- Keyed topics (one instance per goal id): Fast DDS's default of 10 instances
             silently refuses the 11th goal of a long-lived writer or reader. Fast DDS needs
             max_samples >= max_instances * max_samples_per_instance. -->
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>4096</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- Bulk streams (benchmarks, replays faster than real time): deep writer history so a
         briefly slower reader is caught up from it instead of losing samples. -->
    <data_writer profile_name="pivot.bulk">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4000</depth></historyQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>

    <!-- Recorder and echo: reliable, deep history, so nothing is lost while the writer
         thread drains the queue. Volatile: a recording starts when the recorder does. -->
    <data_reader profile_name="pivot.record">
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>2000</depth></historyQos>
        <!-- Keyed topics (plans, goal states, heartbeats): without these limits Fast DDS's
             default of 10 instances silently dropped every plan after the 10th from a
             recording. The history is dynamic, so the product below is a bound, not memory. -->
        <resourceLimitsQos>
          <max_samples>8192000</max_samples>
          <max_instances>4096</max_instances>
          <max_samples_per_instance>2000</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
