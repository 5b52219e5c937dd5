<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS defaults for this project's processes (sma_common.process.configure_middleware), used
     only when the user has no XML profile file of their own.
     heartbeatPeriod: a reliable writer learns that its readers have the last samples only from
     the ACKNACK that answers its next heartbeat, 3 s apart by default. A node that waits for
     that before it exits (the simulator's last samples, the MPC's final 0 V reaching the
     recorder) then waits up to 3 s; at 100 ms it waits about 0.1 s, and a sample lost under
     load is repaired as much sooner. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="sma_default_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>100000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
