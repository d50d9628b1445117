<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Skein endpoint QoS profiles (Fast DDS 2.9), shared by every communication model.

  skein-ground, skein-agent and skein-sim load this file (the endpoints.xml beside the run's
  qos FILE, else deploy/qos/endpoints.xml of the build tree) and then the qos FILE, which holds
  only the emulated communication model: a data_reader profile "delay_model" carrying the
  skein.delay.* properties (deploy/qos/{ideal,paper_delay,fixed2,lossy,wifi,radio_far,degraded}.xml;
  docs/communication.md says what each key does). Swapping that
  file changes the model; a change of endpoint QoS is made here, once, for every model. A qos
  FILE must not redefine a profile of this file: Fast DDS keeps the first definition of a name
  (this file's) and logs an error for the other.

  Delay: Fast DDS 2.9 does not implement LatencyBudget, so the delay is applied
  by the receiving agent from the plan's step stamp: at step k it uses the
  newest plan stamped <= k - 1 - d, d in [min_steps, max_steps] drawn per
  (receiver, sender, step) from `seed` (skein::DelayModel); a plan is lost with
  drop_probability per (receiver, sender, stamp). Beyond whole steps, latency_ms
  and jitter_ms make a plan usable from the first step at or after its arrival,
  burst_loss and burst_s run a Gilbert-Elliott channel per link, outage_every_s
  and outage_s take each link down, and range_half_loss_m and range_width_m lose
  plans more the farther apart the two UAVs are. The delay-seed option of
  skein-ground and skein-sim replaces the seed. Checked when loaded: integers
  0 <= min_steps <= max_steps <= 20, drop_probability in [0, 1] (the scenario's
  delay ranges), each skein.* property given once, every KEEP_LAST depth below
  >= 1, and the plan_reader history depth below >= max_steps + 2.

  Data sharing is OFF on every endpoint (Fast DDS turns it on by default for
  bounded types): its segments hold inter-process mutexes, and a process
  SIGKILLed while holding one makes its peers abort ("Interprocess mutex
  timeout ... owner died"). Samples go through the transports of the
  participant profile (deploy/dds/*.xml: shared memory and UDP on one host).

  Memory: every endpoint's history is DYNAMIC_REUSABLE (a payload is allocated when a sample
  first needs it, then reused), not Fast DDS's PREALLOCATED_WITH_REALLOC, which reserves its
  pools up front at the types' bounded sizes (a tick bounds 128 plans): that took 9 MB of each
  agent's 33 MB RSS (measured: 32.7 -> 23.6 MB per agent in a 50-agent run, the same step time).

  Heartbeats: the per-step writers (plan, telemetry, tick, reference, status) have heartbeat
  piggyback OFF. With it, Fast DDS appends a HEARTBEAT to the DATA it sends and every reader
  answers with an ACKNACK: one more message (and an event-thread wake-up) per sample per
  reader, which doubled the N^2 plan traffic of a lockstep step. Their readers acknowledge on
  the periodic heartbeats only (plans every 1 s, the rest every 100 ms), which also repair a
  lost sample; on loopback losses are rare. The durable mission and obstacle map keep it: a
  late reader of those must get the one sample at once (without it, an agent flooded by a
  rogue obstacles writer was seen never to get the ground station's map).

  Topics / profiles (keyed topics allow 136 instances: 128 UAVs + margin; the
  Fast DDS default max_instances is only 10):
    plan_*       UavPlan: RELIABLE, KEEP_LAST 8 per UAV (>= d_max + 2),
                 VOLATILE (agents are matched before step 0), lifespan 3 s of
                 simulated time (> horizon 5 x 0.5 s = 2.5 s): plans older than
                 the horizon are never delivered. Lifespan is a wall-clock QoS,
                 so the agent applies it in the run's time base: divided by
                 time_scale in realtime runs, and not at all in lockstep runs
                 (which may run slower than real time), where the controller
                 discards plans older than max_plan_age_steps by their stamp.
                 AUTOMATIC liveliness, lease 2 s: a neighbour's lost agent
                 frees its UAV id for the restarted one.
    telemetry_*  UavTelemetry: RELIABLE, KEEP_LAST 32 per UAV, TRANSIENT_LOCAL: a
                 ground station restarted with skein-ground's resume option gets the
                 steps the agents flew while it was gone (lockstep: at most two;
                 realtime: the last 32 or, if more, one heartbeat
                 timeout of steps and 8: skein::dds::telemetryHistoryDepth, set
                 per run; the older ones are named lost).
    status_*     AgentStatus: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per UAV,
                 AUTOMATIC liveliness, lease 2 s: the ground station names a
                 killed agent within the lease.
    mission_*    Mission: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 (an agent
                 started before or after the ground station gets it).
    obstacles_*  ObstacleMap: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 (the
                 newest revision; an update reaches running agents).
    reference_*  ReferenceWindow: RELIABLE, KEEP_LAST 8, VOLATILE.
    tick_*       StepTick: RELIABLE, KEEP_LAST 8, VOLATILE, AUTOMATIC
                 liveliness, lease 2 s: agents notice a lost ground station.
  Relayed plans (skein-ground's plan-exchange relayed, the lockstep default): each plan rides in
  its UAV's telemetry to the ground station and, with every other plan of that step, in the next
  tick to every agent; agents then create no plan_* endpoints, and only the skein.delay.*
  properties of the qos FILE apply (the delay model is the same either way).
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
          <max_samples>1088</max_samples>
          <max_instances>136</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- See "Heartbeats" above. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- Lease 2 s: a neighbour whose agent died frees its UAV id for the
             restarted one (AgentSession::onPlanWriterGone). -->
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <lifespan>
          <duration>
            <sec>3</sec>
          </duration>
        </lifespan>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 1000 ms: every agent writes to every other one (N^2
           writer-reader pairs: 4032 with 64 agents), so a short period would
           flood the host with heartbeats and acknowledgements. -->
      <times>
        <heartbeatPeriod>
          <sec>1</sec>
          <nanosec>0</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="plan_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1088</max_samples>
          <max_instances>136</max_instances>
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
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
        </liveliness>
        <lifespan>
          <duration>
            <sec>3</sec>
          </duration>
        </lifespan>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- No delay model here: it is the one profile of the run's qos file
           ("delay_model"), so that the models share every endpoint QoS. -->
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- ======================================================= telemetry -->
    <data_writer profile_name="telemetry_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>4352</max_samples>
          <max_instances>136</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- See "Heartbeats" above. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 100 ms (default 3 s): a writer with few readers
           learns within ~0.1 s that its samples arrived (a lost one is
           repaired as fast). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="telemetry_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>4352</max_samples>
          <max_instances>136</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <!-- ========================================================== status -->
    <data_writer profile_name="status_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>136</max_samples>
          <max_instances>136</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- See "Heartbeats" above. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 100 ms (default 3 s): a writer with few readers
           learns within ~0.1 s that its samples arrived (a lost one is
           repaired as fast). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="status_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>136</max_samples>
          <max_instances>136</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 100 ms (default 3 s): a writer with few readers
           learns within ~0.1 s that its samples arrived (a lost one is
           repaired as fast). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 100 ms (default 3 s): a writer with few readers
           learns within ~0.1 s that its samples arrived (a lost one is
           repaired as fast). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <!-- See "Heartbeats" above. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 100 ms (default 3 s): a writer with few readers
           learns within ~0.1 s that its samples arrived (a lost one is
           repaired as fast). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <!-- See "Heartbeats" above. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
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
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <!-- Heartbeat every 100 ms (default 3 s): a writer with few readers
           learns within ~0.1 s that its samples arrived (a lost one is
           repaired as fast). -->
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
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
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
          <announcement_period>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
