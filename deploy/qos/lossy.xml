<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein communication model (Fast DDS 2.9 profile file): lossy

  Emulates: The paper's delay (d uniform in 0..2) plus 20 % of the plans lost
  (drawn per receiver, sender and stamp with the seed below).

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
            <value>2</value>
          </property>
          <property>
            <name>skein.delay.drop_probability</name>
            <value>0.2</value>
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
