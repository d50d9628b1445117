<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein communication model (Fast DDS 2.9 profile file): degraded

  Emulates: A degraded link: 1 s ± 0.3 s latency and 20 % of the plans lost in bursts
  of 2 s on average (a Gilbert–Elliott channel per link).

  Swapping this file (the qos FILE option of skein-ground, skein-agent and skein-sim) is the
  only change needed to change the communication model. It holds only the model; the endpoint
  QoS every model shares, and what these properties mean, is in deploy/qos/endpoints.xml,
  which the programs load first; docs/communication.md says what each model does.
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
            <value>0</value>
          </property>
          <property>
            <name>skein.delay.seed</name>
            <value>1</value>
          </property>
          <property>
            <name>skein.delay.latency_ms</name>
            <value>1000</value>
          </property>
          <property>
            <name>skein.delay.jitter_ms</name>
            <value>300</value>
          </property>
          <property>
            <name>skein.delay.burst_loss</name>
            <value>0.2</value>
          </property>
          <property>
            <name>skein.delay.burst_s</name>
            <value>2.0</value>
          </property>
        </properties>
      </propertiesPolicy>
    </data_reader>
  </profiles>
</dds>
