<?xml version="1.0" encoding="UTF-8"?>
<!-- The motorway e0 e1 as motorway3's (3 lanes of 3.5 m, 120 km/h, spreadType="center"); the
     opposite carriageway w1 w0; the bridge b, two lanes crossing at x = 2000 m, no node in
     common with the motorway, so no junction: its cars pass over the motorway, not onto it. -->
<edges>
    <edge id="e0" from="n0" to="n1" numLanes="3" width="3.5" speed="33.33" spreadType="center"/>
    <edge id="e1" from="n1" to="n2" numLanes="3" width="3.5" speed="33.33" spreadType="center"/>
    <edge id="w1" from="o2" to="o1" numLanes="3" width="3.5" speed="33.33" spreadType="center"/>
    <edge id="w0" from="o1" to="o0" numLanes="3" width="3.5" speed="33.33" spreadType="center"/>
    <edge id="b" from="b0" to="b1" numLanes="2" width="3.5" speed="22.22" spreadType="center"/>
</edges>
