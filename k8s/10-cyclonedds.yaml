# Cyclone DDS for a Kubernetes network: pod networks rarely carry multicast,
# so discovery is unicast to the three fixed services by their headless
# Service names (services.yaml; they resolve to the pod IPs, ready or not).
# Actors are not listed: they only talk to these three, which learn an actor's
# address from its first discovery message. The image's entrypoint waits until
# PSE_DDS_PEERS resolve, since Cyclone resolves peers once, at start-up.
apiVersion: v1
kind: ConfigMap
metadata:
  name: pse-cyclonedds
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
data:
  cyclonedds.xml: |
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
            <Peer address="pse-replay"/>
            <Peer address="pse-quantifier"/>
            <Peer address="pse-learner"/>
          </Peers>
        </Discovery>
        <Internal>
          <Watermarks>
            <WhcHigh>8MB</WhcHigh>
          </Watermarks>
        </Internal>
      </Domain>
    </CycloneDDS>
