<?xml version="1.0" encoding="UTF-8"?>
<!-- lane_change: roads; priority decides right of way at unsignalised junctions -->
<edges>
    <edge id="road" from="A" to="B" numLanes="3" speed="13.89" priority="1"/>
</edges>
