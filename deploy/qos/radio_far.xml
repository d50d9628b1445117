<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein communication model (Fast DDS 2.9 profile file): radio_far

  Emulates: A long-range telemetry radio near the edge of its range: 250 ± 100 ms
  latency, fades 10 % of the time lasting 1 s on average, a 5 s outage of each link once a
  minute, and half of the plans lost at 4 km.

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
            <value>250</value>
          </property>
          <property>
            <name>skein.delay.jitter_ms</name>
            <value>100</value>
          </property>
          <property>
            <name>skein.delay.burst_loss</name>
            <value>0.1</value>
          </property>
          <property>
            <name>skein.delay.burst_s</name>
            <value>1.0</value>
          </property>
          <property>
            <name>skein.delay.outage_every_s</name>
            <value>60</value>
          </property>
          <property>
            <name>skein.delay.outage_s</name>
            <value>5</value>
          </property>
          <property>
            <name>skein.delay.range_half_loss_m</name>
            <value>4000</value>
          </property>
          <property>
            <name>skein.delay.range_width_m</name>
            <value>400</value>
          </property>
        </properties>
      </propertiesPolicy>
    </data_reader>
  </profiles>
</dds>
