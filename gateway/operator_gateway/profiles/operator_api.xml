<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profiles of the operator API topics (DESIGN §3), loaded next to the mesh's default
  file by operator_gateway, `pivot move`, the tests and the benchmark.
  Why a file of its own: the API topics are keyed by goal id, and Fast DDS's default resource
  limits allow 10 instances per writer/reader. A reader of pivot/api/goal keeps an instance per
  goal id for as long as the operator's writer lives, so with the defaults the 11th goal of a
  long-lived operator client was silently dropped. These profiles have the QoS of DESIGN §3 and
  room for 5000 goal ids.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <!-- pivot/api/goal and pivot/api/cancel: reliable, volatile. -->
    <data_writer profile_name="pivot.api.goal">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>20000</max_samples>
          <max_instances>5000</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="pivot.api.goal">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>20000</max_samples>
          <max_instances>5000</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- pivot/api/goal_state: reliable, transient-local, keep-last 1 per goal. -->
    <data_writer profile_name="pivot.api.goal_state">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>5000</max_samples>
          <max_instances>5000</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="pivot.api.goal_state">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>5000</max_samples>
          <max_instances>5000</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

  </profiles>
</dds>
