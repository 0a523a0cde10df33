<?xml version="1.0" encoding="UTF-8"?>
<!-- ramp3: a straight three-lane motorway (3.5 m lanes, 120 km/h) along +x with a one-lane
     on-ramp (80 km/h) from the south joining at n1 as a fourth, acceleration lane, which
     drops at n2 after 300 m. Edges keep SUMO's default spreadType="right": the node line is
     the left edge of the carriageway, so the through lanes run straight on across the
     junctions (centres y = -8.75, -5.25, -1.75) and the acceleration lane lies right of them
     (y = -12.25). -->
<nodes>
    <node id="n0" x="0.0" y="0.0"/>
    <node id="n1" x="1500.0" y="0.0"/>
    <node id="n2" x="1800.0" y="0.0"/>
    <node id="n3" x="3500.0" y="0.0"/>
    <node id="r0" x="1000.0" y="-80.0"/>
</nodes>
