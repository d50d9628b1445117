<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein communication model (Fast DDS 2.9 profile file): ideal

  Emulates: No emulated network effects: every plan is usable at the step after it
  was computed (d = 0, age 1), no loss.

  Swapping this file (the qos FILE option of skein-ground, skein-agent and skein-sim) is the
  only change needed to change the communication model. It holds only the model; the endpoint
  QoS every model shares, and what these properties mean, is in deploy/qos/endpoints.xml,
  which the programs load first.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- A reader profile only because Fast DDS parses properties in endpoint profiles; no
         reader is created from it. -->
    <data_reader profile_name="delay_model">
      <propertiesPolicy>
        <properties>
          <property>
            <name>skein.delay.min_steps</name>
            <value>0</value>
          </property>
          <property>
            <name>skein.delay.max_steps</name>
            <value>0</value>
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
  </profiles>
</dds>
