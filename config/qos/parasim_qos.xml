<?xml version="1.0" encoding="UTF-8" ?>
<!--
  parasim QoS profiles for Fast DDS 2.9, one per role; the code asks for them by name
  (server/transport/qos.h). Why each value was chosen: docs/transport.md, "QoS per role".

  Liveliness: the stream and catalog writers assert AUTOMATIC liveliness with a 2 s lease
  (announced every 0.5 s), so a client notices a server that died within about 2 s.

  Durations are written as sec + nanosec. Resource limits: Fast DDS' defaults cap a reader or
  writer at 10 instances; 0 lifts that (a server hosts many sessions, a catalog reader sees all
  of them).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <transport_descriptors>
      <!-- UDPv4 bound to the loopback interface only: tests never leave the host. -->
      <transport_descriptor>
        <transport_id>parasim.udp.loopback</transport_id>
        <type>UDPv4</type>
        <!-- Unicast discovery probes participant ids 0..maxInitialPeersRange-1 on the initial
             peer: Fast DDS' default of 4 leaves processes with ids of 4 and more unable to find
             each other (many servers and clients on one host, parallel tests). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <!-- A send buffer of 4 MiB instead of the system's default (212992 bytes on Debian 12):
             a server's state writer sends the samples of many sessions, and a burst (a
             lockstep STEP, a tick of hundreds of sessions) must not wait for the kernel. The
             receive buffer stays the system's: a large one let a client that flooded the server
             queue thousands of the reply writer's GAP messages, which Fast DDS 2.9 worked
             through for minutes (server_resources_test). A display that subscribes to
             hundreds of sessions asks for a large receive buffer itself
             (ClientOptions::receive_buffer_bytes). The kernel caps the sizes at
             net.core.wmem_max / rmem_max and takes the memory only as data waits. -->
        <sendBufferSize>4194304</sendBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <!-- ===================================================================== participants -->

    <!-- Servers and clients on a network: Fast DDS' builtin transports (UDPv4 with multicast
         discovery, plus shared memory on one host). -->
    <participant profile_name="parasim.participant">
      <rtps>
        <name>parasim</name>
        <!-- The builtin transports' send buffer, for the same reason as the loopback
             transport's above (and its receive buffer left as the system's, for the same
             reason). -->
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
      </rtps>
    </participant>

    <!-- Tests and single-host setups: unicast discovery through 127.0.0.1 (loopback has no
         multicast), UDP bound to 127.0.0.1, and no shared memory. With Fast DDS 2.9.1's
         shared-memory transport, a short-lived client (parasim-ctl) took 2.6-3.0 s to match a
         server in most runs, and a busy server logged "Buffer is being invalidated" warnings by
         the thousand; over UDP alone a ctl call takes 0.15-0.3 s (docs/transport.md). -->
    <participant profile_name="parasim.participant.loopback">
      <rtps>
        <name>parasim.loopback</name>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <!-- A new participant is often found only at the other side's next periodic
               announcement (Fast DDS' default period: 3 s): a short-lived parasim-ctl then took
               up to 3 s. Every 0.25 s it takes 0.2-0.5 s; the cost is one small datagram per
               initial-peer port (32) per period and participant, on loopback only. -->
          <discovery_config>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>250000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>parasim.udp.loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- ====================================================================== state stream -->
    <!-- Latest value per session: reliable + transient-local so that a late joiner is sure to
         get the newest sample of every session; keep-last 1 so that a slow reader never blocks
         the writer (reliability repairs only the newest sample). -->
    <data_writer profile_name="parasim.state.writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <!-- No heartbeat in every sample's datagram: with one sample kept there is nothing to
             repair but the newest, and each piggybacked heartbeat made every reader answer with
             an acknowledgement, a datagram back per sample and reader (100 sessions at 50 Hz
             and one display: 20 % fewer datagrams without). The periodic heartbeat below
             still repairs a lost last sample. -->
        <disable_heartbeat_piggyback>true</disable_heartbeat_piggyback>
        <!-- One writer carries every session of a server. Synchronous: each sample leaves as
             its own datagram, from the server's publishing thread. Asynchronous publishing put
             many sessions' samples into one datagram, but with keep-last 1 a sample that Fast
             DDS' sending thread had not sent yet was replaced by the next one of its session:
             a burst (a lockstep STEP of 100 samples, a 1 kHz stream) reached a reader that
             keeps 256 samples as its last sample only (docs/transport.md). -->
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
        <!-- A sent sample is "underway" for at most 5 ms, in which a NACK for it is not
             answered (Fast DDS' default: 0). With 0, every write armed a timer that fired at once: an
             event-thread wake-up and a lock of the writer per sample and reader, competing with
             the publishing thread for the writer's mutex and for the two cores. The timer is
             armed by the first write after it last fired and is not pushed back by later ones
             (Fast DDS 2.9.1, ReaderProxy::add_change and TimedEvent::restart_timer), so a
             continuous stream's samples are answered again within 5 ms: a lost one is
             repaired at the next heartbeat after that (100 ms here, 10 ms for commands and
             replies). Lockstep STEP beside an SM2 RUN_UNTIL (bench/lockstep_bench.cc), p99 in
             six interleaved pairs: 1.47-1.87 -> 0.80-1.85 ms (medians 1.68 -> 1.20); the bare
             ping-pong beside the same load 0.61-1.78 -> 0.26-0.34 ms, idle unchanged. Set on
             every writer of the file. -->
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.state.reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- A plotting client that wants the live stream only: no repairs, no history on join.
         Compatible with parasim.state.writer (a reader may ask for less than is offered). -->
    <data_reader profile_name="parasim.state.reader.best_effort">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- ==================================================================== sensor streams -->
    <!-- Hardware in the loop (docs/hil.md): a writer per session with sensors, an instance per
         sensor. The writer is the state writer's (keep-last 1, reliable, transient-local,
         synchronous: each sample leaves as its own datagram at once), the reader keeps 256
         samples per sensor, so that a flight computer stepping 10 ms at a time takes every
         sample of a 1 kHz IMU. A sample whose datagram is lost and that the writer has already
         replaced cannot be repaired: seq shows the gap. -->
    <data_writer profile_name="parasim.sensors.writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.sensors.reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>256</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- ===================================================================== event stream -->
    <!-- Events are rare and each one matters (a deployment and its line stretch may come a few
         milliseconds apart): reliable, transient-local, the last 32 per session. -->
    <data_writer profile_name="parasim.events.writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
          <allocated_samples>32</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.events.reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- ========================================================= catalog: session and server info -->
    <!-- The catalog: reliable, transient-local, keep-last 1 per instance. A client that starts
         after the server sees every session's current status at once. -->
    <data_writer profile_name="parasim.info.writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </announcement_period>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.info.reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- ================================================================ commands and replies -->
    <!-- Request/reply: reliable and volatile (a command is meant for the servers present when it
         is sent; an old reply is of no use to a new client). Commands have no key: keep-all with
         at most 256 samples on both sides is a bounded queue with flow control, so a client that
         floods the server is slowed down by reliability (its write blocks) instead of growing
         the server's memory, and no command is dropped. Replies have no key either (see the
         reply writer). A client waits until its reply reader is matched before it sends a
         command. -->
    <data_writer profile_name="parasim.command.writer">
      <!-- Command and Reply hold unbounded members (mission_yaml, message, sessions): with the
           default preallocated pool the server's memory grew with every burst of commands
           (server_resources_test); a pool that grows payloads as needed and reuses them stays
           flat after the first burst. (DYNAMIC_REUSABLE stalled the reply writer after 1024
           replies in Fast DDS 2.9.) -->
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <!-- A full queue makes write fail after 5 ms: Fast DDS 2.9 does not end the wait
               when acknowledgements arrive, so every full queue stalled the writer for the
               whole blocking time (its default 0.1 s, and a failed STEP after it). The client
               library then waits for the acknowledgements (DataWriter::wait_for_acknowledgments
               returns as they come) and writes again, within the call's timeout. -->
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>5000000</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <times>
        <!-- The server acknowledges commands when a heartbeat asks; a client stepping every
             0.2 ms fills the queue of 256 in 50 ms, so the heartbeat comes every 10 ms (only
             while commands are unacknowledged). -->
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.command.reader">
      <!-- Command and Reply hold unbounded members (mission_yaml, message, sessions): with the
           default preallocated pool the server's memory grew with every burst of commands
           (server_resources_test); a pool that grows payloads as needed and reuses them stays
           flat after the first burst. (DYNAMIC_REUSABLE stalled the reply writer after 1024
           replies in Fast DDS 2.9.) -->
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>256</max_samples_per_instance>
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

    <data_writer profile_name="parasim.reply.writer">
      <!-- Each reply's payload is allocated at its own size and freed when the reply leaves
           the history. Fast DDS sizes preallocated payloads by the type's bound, and the
           generated bound of Reply's unbounded members (a sequence counts as 100 elements) is
           86 KB: with PREALLOCATED_WITH_REALLOC the 4096 replies kept grew the server (and
           every client's reader) towards 350 MB under a flood (server_resources_test: 190-260
           MiB; with this policy 22 MiB, flat). DYNAMIC_REUSABLE stalled the reply writer after
           1024 replies in Fast DDS 2.9. -->
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
      <topic>
        <!-- The last 4096 replies to all clients: a write never blocks the server's workers on
             a slow client; a client more than 4096 replies behind loses the oldest. Replies
             are acknowledged every heartbeat (10 ms, as commands are), and in that time a
             client has at most 256 commands in flight (the command writer's queue), so the
             replies to what clients can send are never overwritten before they arrive. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4096</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- TRANSIENT_LOCAL on the writer only (the reply readers stay VOLATILE, so no client
             is sent replies older than itself): a volatile writer drops a reply from its
             history as soon as every reader has acknowledged it, and Fast DDS 2.9 does that
             also inside matched_reader_remove, holding the writer's locator selectors, through
             the flow controller whose thread may at that moment hold its own lock and wait for
             those selectors (resending to a reader that never acknowledges): a deadlock when
             such a reader leaves (docs/transport.md, "Known faults"). A transient-local writer
             drops a reply only when the 4096 kept push it out, on the writing thread. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.reply.reader">
      <!-- Each reply's payload is allocated at its own size and freed when the reply leaves
           the history. Fast DDS sizes preallocated payloads by the type's bound, and the
           generated bound of Reply's unbounded members (a sequence counts as 100 elements) is
           86 KB: with PREALLOCATED_WITH_REALLOC the 4096 replies kept grew the server (and
           every client's reader) towards 350 MB under a flood (server_resources_test: 190-260
           MiB; with this policy 22 MiB, flat). DYNAMIC_REUSABLE stalled the reply writer after
           1024 replies in Fast DDS 2.9. -->
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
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

    <!-- ================================================================ state frames -->
    <!-- The state stream of a server's sessions in batches (idl::StateFrame, docs/transport.md
         "State frames"): one frame per pass of the server's scheduler over the sessions due,
         for displays of hundreds of sessions. Reliable and volatile: a stream, not a latest
         value (a late joiner gets the newest state of each session from the state topic).
         Keep-last 64 frames on the writer: a reader that falls further behind loses whole
         frames, never blocks the server. Frames go at least every 2 ms while states come, so
         64 is 0.13 s of a burst (a lockstep STEP of hundreds of samples on a machine so busy
         that the STEP's thread is descheduled between samples made 16 too few in a test). Payloads allocated at their size (the type's bound, 256 States, is
         about 400 KB). -->
    <data_writer profile_name="parasim.state_frame.writer">
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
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
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="parasim.state_frame.reader">
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>0</max_samples>
          <max_instances>0</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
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

  </profiles>
</dds>
