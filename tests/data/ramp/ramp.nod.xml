<?xml version="1.0" encoding="UTF-8"?>
<!-- A test fixture: a three-lane motorway with a one-lane on-ramp joining as a fourth
     (acceleration) lane that drops again after 300 m. Built into ramp.net.xml by
     tests/data/ramp/build.sh (netconvert, as scripts/build_nets.sh builds the bundled nets). -->
<nodes>
    <node id="n0" x="0.0" y="0.0"/>
    <node id="n1" x="1000.0" y="0.0"/>
    <node id="n2" x="1300.0" y="0.0"/>
    <node id="n3" x="2000.0" y="0.0"/>
    <node id="r0" x="600.0" y="-60.0"/>
</nodes>
