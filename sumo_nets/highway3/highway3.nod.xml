<?xml version="1.0" encoding="UTF-8"?>
<!-- highway3: straight road along +x at y = 0, the paper's geometry (3 lanes of 4 m).
     Three edges in sequence so that code is exercised across edge boundaries. -->
<nodes>
    <node id="n0" x="0" y="0"/>
    <node id="n1" x="1000" y="0"/>
    <node id="n2" x="2000" y="0"/>
    <node id="n3" x="3500" y="0"/>
</nodes>
