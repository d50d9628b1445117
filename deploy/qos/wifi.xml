<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein communication model (Fast DDS 2.9 profile file): wifi

  Emulates: A Wi-Fi mesh between the aircraft: 20 ± 10 ms latency, 1 % of the plans
  lost independently, short fades (5 % of the time, 0.5 s on average), and loss rising with
  range: half of the plans lost at 1.5 km.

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
            <value>0.01</value>
          </property>
          <property>
            <name>skein.delay.seed</name>
            <value>1</value>
          </property>
          <property>
            <name>skein.delay.latency_ms</name>
            <value>20</value>
          </property>
          <property>
            <name>skein.delay.jitter_ms</name>
            <value>10</value>
          </property>
          <property>
            <name>skein.delay.burst_loss</name>
            <value>0.05</value>
          </property>
          <property>
            <name>skein.delay.burst_s</name>
            <value>0.5</value>
          </property>
          <property>
            <name>skein.delay.range_half_loss_m</name>
            <value>1500</value>
          </property>
          <property>
            <name>skein.delay.range_width_m</name>
            <value>150</value>
          </property>
        </properties>
      </propertiesPolicy>
    </data_reader>
  </profiles>
</dds>
