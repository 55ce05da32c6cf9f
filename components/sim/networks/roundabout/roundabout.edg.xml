<?xml version="1.0" encoding="UTF-8"?>
<!-- roundabout: roads; priority decides right of way at unsignalised junctions -->
<edges>
    <edge id="ring_RE_RN" from="RE" to="RN" numLanes="1" speed="8.33" priority="2" shape="20.00,0.00 19.62,3.90 18.48,7.65 16.63,11.11 14.14,14.14 11.11,16.63 7.65,18.48 3.90,19.62 0.00,20.00"/>
    <edge id="ring_RN_RW" from="RN" to="RW" numLanes="1" speed="8.33" priority="2" shape="0.00,20.00 -3.90,19.62 -7.65,18.48 -11.11,16.63 -14.14,14.14 -16.63,11.11 -18.48,7.65 -19.62,3.90 -20.00,0.00"/>
    <edge id="ring_RW_RS" from="RW" to="RS" numLanes="1" speed="8.33" priority="2" shape="-20.00,0.00 -19.62,-3.90 -18.48,-7.65 -16.63,-11.11 -14.14,-14.14 -11.11,-16.63 -7.65,-18.48 -3.90,-19.62 -0.00,-20.00"/>
    <edge id="ring_RS_RE" from="RS" to="RE" numLanes="1" speed="8.33" priority="2" shape="-0.00,-20.00 3.90,-19.62 7.65,-18.48 11.11,-16.63 14.14,-14.14 16.63,-11.11 18.48,-7.65 19.62,-3.90 20.00,-0.00"/>
    <edge id="E_in" from="E" to="RE" numLanes="1" speed="13.89" priority="1"/>
    <edge id="E_out" from="RE" to="E" numLanes="1" speed="13.89" priority="1"/>
    <edge id="N_in" from="N" to="RN" numLanes="1" speed="13.89" priority="1"/>
    <edge id="N_out" from="RN" to="N" numLanes="1" speed="13.89" priority="1"/>
    <edge id="W_in" from="W" to="RW" numLanes="1" speed="13.89" priority="1"/>
    <edge id="W_out" from="RW" to="W" numLanes="1" speed="13.89" priority="1"/>
    <edge id="S_in" from="S" to="RS" numLanes="1" speed="13.89" priority="1"/>
    <edge id="S_out" from="RS" to="S" numLanes="1" speed="13.89" priority="1"/>
    <roundabout nodes="RE RN RW RS" edges="ring_RE_RN ring_RN_RW ring_RW_RS ring_RS_RE"/>
</edges>
