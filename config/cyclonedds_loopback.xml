<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback-only discovery without multicast (what ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
     generates in rmw_cyclonedds). Use it for every process of a session, ROS ones included:
     export CYCLONEDDS_URI=file://$PWD/config/cyclonedds_loopback.xml -->
<CycloneDDS>
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
