<!-- Loopback-only Cyclone DDS configuration for local runs and every test.
     Pins the interface to lo, never multicasts, and discovers peers by unicast
     on 127.0.0.1 only, so no DDS traffic leaves the machine. Large fragments make
     MB-size weights cheap on loopback. Compiled into the binaries as the default;
     set CYCLONEDDS_URI to use another configuration. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>60000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
