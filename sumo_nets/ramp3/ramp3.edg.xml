<?xml version="1.0" encoding="UTF-8"?>
<!-- ramp3's edges: e0 (3 lanes), acc (4 lanes: the ramp's acceleration lane is lane 0),
     e1 (3 lanes: the acceleration lane has dropped), and the on-ramp `ramp` (1 lane). -->
<edges>
    <edge id="e0" from="n0" to="n1" numLanes="3" width="3.5" speed="33.33"/>
    <edge id="acc" from="n1" to="n2" numLanes="4" width="3.5" speed="33.33"/>
    <edge id="e1" from="n2" to="n3" numLanes="3" width="3.5" speed="33.33"/>
    <edge id="ramp" from="r0" to="n1" numLanes="1" width="3.5" speed="22.22"/>
</edges>
