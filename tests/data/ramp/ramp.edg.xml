<?xml version="1.0" encoding="UTF-8"?>
<edges>
    <edge id="A" from="n0" to="n1" numLanes="3" speed="33.33" width="3.5" spreadType="center"/>
    <edge id="B" from="n1" to="n2" numLanes="4" speed="33.33" width="3.5" spreadType="center"/>
    <edge id="C" from="n2" to="n3" numLanes="3" speed="33.33" width="3.5" spreadType="center"/>
    <edge id="ramp" from="r0" to="n1" numLanes="1" speed="22.22" width="3.5"/>
</edges>
