<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein QoS profiles (Fast DDS 2.9): fixed2

  Emulates: Worst case of the paper's model: every plan arrives exactly
  2 steps late, no loss.

  The DDS link itself stays RELIABLE; delay and loss are emulated by the
  agent's receive path from the skein.delay.* properties of "plan_reader"
  (d_min/d_max in steps, i.i.d. drop probability, RNG seed). Read them with
    DomainParticipant::get_datareader_qos_from_profile("plan_reader", qos)
    PropertyPolicyHelper::find_property(qos.properties(), "skein.delay.max_steps")
  The four files deploy/qos/{ideal,paper_delay,fixed2,lossy}.xml are
  identical except for these properties; keep them in sync.

  Load together with a participant profile (deploy/dds/*.xml):
    DomainParticipantFactory::get_instance()->load_XML_profiles_file(file)

  Topics / profiles:
    plan_*       UavPlan: RELIABLE, KEEP_LAST 8 per UAV (>= d_max + 2),
                 VOLATILE, lifespan 3 s (> horizon 5 x 0.5 s = 2.5 s) so stale
                 plans are never delivered. Lifespan is wall-clock time.
    telemetry_*  UavTelemetry: RELIABLE, KEEP_LAST 32 per UAV, VOLATILE.
    mission_*    Mission: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 (late joiners
                 get the mission).
    obstacles_*  ObstacleMap: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1.
    reference_*  ReferenceWindow: RELIABLE, KEEP_LAST 8, VOLATILE.
    tick_*       StepTick: RELIABLE, KEEP_LAST 8, VOLATILE.
  Keyed topics allow 72 instances (64 UAVs + margin); the Fast DDS default
  max_instances is only 10.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- ============================================================ plan -->
    <data_writer profile_name="plan_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>576</max_samples>
          <max_instances>72</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <lifespan>
          <duration>
            <sec>3</sec>
          </duration>
        </lifespan>
      </qos>
    </data_writer>

    <data_reader profile_name="plan_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>576</max_samples>
          <max_instances>72</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <lifespan>
          <duration>
            <sec>3</sec>
          </duration>
        </lifespan>
      </qos>
      <!-- Emulated network model, applied by the agent on reception. -->
      <propertiesPolicy>
        <properties>
          <property>
            <name>skein.delay.min_steps</name>
            <value>2</value>
          </property>
          <property>
            <name>skein.delay.max_steps</name>
            <value>2</value>
          </property>
          <property>
            <name>skein.delay.drop_probability</name>
            <value>0.0</value>
          </property>
          <property>
            <name>skein.delay.seed</name>
            <value>1</value>
          </property>
        </properties>
      </propertiesPolicy>
    </data_reader>

    <!-- ======================================================= telemetry -->
    <data_writer profile_name="telemetry_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>2304</max_samples>
          <max_instances>72</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_writer>

    <data_reader profile_name="telemetry_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>2304</max_samples>
          <max_instances>72</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- ========================================================= mission -->
    <data_writer profile_name="mission_writer">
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
    </data_writer>

    <data_reader profile_name="mission_reader">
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
    </data_reader>

    <!-- ======================================================= obstacles -->
    <data_writer profile_name="obstacles_writer">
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
    </data_writer>

    <data_reader profile_name="obstacles_reader">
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
    </data_reader>

    <!-- ======================================================= reference -->
    <data_writer profile_name="reference_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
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
    </data_writer>

    <data_reader profile_name="reference_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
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
    </data_reader>

    <!-- ============================================================ tick -->
    <data_writer profile_name="tick_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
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
    </data_writer>

    <data_reader profile_name="tick_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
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
    </data_reader>
  </profiles>
</dds>
