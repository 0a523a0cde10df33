<?xml version="1.0" encoding="UTF-8"?>
<!-- crossing3: motorway3 (along +x at y = 0) with its opposite carriageway 14 m to the left
     (along -x) and a road that crosses both at x = 2000 m without a junction (a bridge). -->
<nodes>
    <node id="n0" x="0" y="0"/>
    <node id="n1" x="1500" y="0"/>
    <node id="n2" x="4000" y="0"/>
    <node id="o2" x="4000" y="14"/>
    <node id="o1" x="1500" y="14"/>
    <node id="o0" x="0" y="14"/>
    <node id="b0" x="2000" y="-300"/>
    <node id="b1" x="2000" y="300"/>
</nodes>
