<?xml version="1.0" encoding="UTF-8"?>
<!-- motorway3: straight road along +x at y = 0, realistic geometry (3 lanes of 3.5 m). -->
<nodes>
    <node id="n0" x="0" y="0"/>
    <node id="n1" x="1500" y="0"/>
    <node id="n2" x="4000" y="0"/>
</nodes>
