<?xml version="1.0" encoding="UTF-8"?>
<!-- Pins Cyclone DDS to loopback (DESIGN.md, "DDS rules"): interface lo only, no multicast,
     unicast discovery to 127.0.0.1. Every test and the default local deployment use this file
     through CYCLONEDDS_URI. Multi-host deployments bring their own file; nothing else changes. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- indices count per domain: a run is vehicles.count + 4 participants (physics, channel,
           ROSV, launcher) plus observers, 20 at the largest swarm (16 vehicles, issue 33); 32
           leaves 13 for observers. deploy/include/shoal/deploy/manifest.hpp's
           kMaxAutoParticipantIndex is the same number (the multi-host configs shoal writes). -->
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- How long a deleted writer waits for readers to acknowledge what it sent (Cyclone's
           default is 1 s). Every reader of the swarm acknowledges within milliseconds; a frozen
           outside reader never does, and would hold each writer of an exiting process for the
           whole period (docs/reliability.md, "Observers"). -->
      <WriterLingerDuration>250ms</WriterLingerDuration>
    </Internal>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
