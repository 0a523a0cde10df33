<?xml version="1.0" encoding="UTF-8"?>
<!-- 3 lanes of 4 m, 25 m/s (90 km/h). spreadType="center": the node line y = 0 is the
     centre of the carriageway, so lane centres are y = -4 (lane 0, rightmost), 0, +4. -->
<edges>
    <edge id="e0" from="n0" to="n1" numLanes="3" width="4" speed="25" spreadType="center"/>
    <edge id="e1" from="n1" to="n2" numLanes="3" width="4" speed="25" spreadType="center"/>
    <edge id="e2" from="n2" to="n3" numLanes="3" width="4" speed="25" spreadType="center"/>
</edges>
