<?xml version="1.0" encoding="UTF-8"?>
<!-- curved3: straight entry (1000 m along +x), a left arc then a right arc (radius 400 m,
     60 degrees each, centre line), straight exit (1400 m along +x). -->
<nodes>
    <node id="n0" x="0" y="0"/>
    <node id="n1" x="1000" y="0"/>
    <node id="n2" x="1346.410" y="200.000"/>
    <node id="n3" x="1692.820" y="400.000"/>
    <node id="n4" x="3092.820" y="400.000"/>
</nodes>
