<?xml version="1.0" encoding="UTF-8"?>
<!-- 3 lanes of 3.5 m, 44.44 m/s (160 km/h). spreadType="center": lane centres are
     y = -3.5 (lane 0, rightmost), 0, +3.5. -->
<edges>
    <edge id="e0" from="n0" to="n1" numLanes="3" width="3.5" speed="44.44" spreadType="center"/>
    <edge id="e1" from="n1" to="n2" numLanes="3" width="3.5" speed="44.44" spreadType="center"/>
</edges>
