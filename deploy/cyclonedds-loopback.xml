<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a single-machine run: everything on loopback, with
     multicast discovery kept on (lo is not multicast-capable by default and
     restricting to 127.0.0.1 would otherwise switch to participant indices,
     at most 9 processes per host).
     A lockstep run moves thousands of samples per second in bursts: ask for
     socket receive buffers up to 4 MiB (without failing where the kernel
     allows less), and ask for a lost sample again after 10 ms instead of
     100 ms, so a rare drop on a loaded machine is repaired within a few
     steps rather than hundreds.
     Data goes by unicast, multicast serves discovery only: on one host a
     multicast sample reaches every process of the run, each of which has to
     receive it and throw it away, so a topic with a second reader (the
     supervisor recording every topic into run.mcap) would cost every
     process, not only the two that read it. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="true"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Internal>
      <SocketReceiveBufferSize max="4MiB"/>
      <NackDelay>10ms</NackDelay>
    </Internal>
  </Domain>
</CycloneDDS>
