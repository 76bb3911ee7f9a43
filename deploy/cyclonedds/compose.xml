<!-- Cyclone DDS on a docker compose network (deploy/docker-compose.yml).
     Docker bridge networks carry multicast unreliably and overlay networks not
     at all, so discovery is unicast: every participant sends its SPDP to the
     three fixed services by their compose names. Actors need not find each
     other (they only talk to the replay, quantifier and learner), so scaled
     actors are never listed. The container's one interface (eth0) is chosen
     automatically. The image's entrypoint waits until the names resolve, as
     Cyclone resolves peers once, at start-up. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>60000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>8</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="replay"/>
        <Peer address="quantifier"/>
        <Peer address="learner"/>
      </Peers>
    </Discovery>
    <Internal>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
