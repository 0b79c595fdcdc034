<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a single-machine run: everything on loopback, with
     multicast discovery kept on (lo is not multicast-capable by default and
     restricting to 127.0.0.1 would otherwise switch to participant indices,
     at most 9 processes per host). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="true"/>
      </Interfaces>
    </General>
  </Domain>
</CycloneDDS>
