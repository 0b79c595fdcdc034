<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a swarm spread over hosts (containers, network namespaces,
     vehicle computers): the network interface Cyclone picks by itself (the
     first non-loopback, multicast-capable one, e.g. eth0), SPDP multicast
     discovery, and the same buffers and NACK delay as the single-machine
     configuration. Where multicast does not cross the network, the launcher's
     unicast discovery (option "discovery", value "unicast") writes a peer
     list instead. Data goes by unicast: every participant of a domain joins
     the same multicast group, so a multicast sample reaches every vehicle of
     the swarm, though each topic has one or a few readers (a drone, its
     neighbours, the supervisor). (No double hyphen in here: XML does not allow it in a
     comment.) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Internal>
      <SocketReceiveBufferSize max="4MiB"/>
      <NackDelay>10ms</NackDelay>
    </Internal>
  </Domain>
</CycloneDDS>
