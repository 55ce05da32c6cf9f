#!/usr/bin/env bash
# Every task network converts and loads in SUMO, with the junctions and lanes its task needs.
# usage: networks_test.sh BUILD_DIR
set -u
nets=$1/sumo
export SUMO_HOME=/usr/share/sumo
pass=0 fail=0
check() { if eval "$2"; then echo "ok: $1"; pass=$((pass+1)); else echo "FAIL: $1"; fail=$((fail+1)); fi; }
for task in three_way four_way five_way roundabout lane_change; do
  net=$nets/$task.net.xml
  check "$task: network built" "[[ -s $net ]]"
  check "$task: sumo loads it and steps" \
    "sumo --net-file $net --begin 0 --end 2 --no-step-log true --xml-validation never >/dev/null 2>&1"
done
count() { grep -c "$2" "$nets/$1.net.xml"; }
check "three_way: one priority junction with three legs" \
  "grep -q '<junction id=\"C\" type=\"priority\"' $nets/three_way.net.xml && [[ \$(count three_way '<edge id=\"[A-Z]*_in\"') -eq 3 ]]"
check "four_way: four legs into a priority junction" \
  "grep -q '<junction id=\"C\" type=\"priority\"' $nets/four_way.net.xml && [[ \$(count four_way '<edge id=\"[A-Z]*_in\"') -eq 4 ]]"
check "five_way: five legs" "[[ \$(count five_way '<edge id=\"A[0-9]_in\"') -eq 5 ]]"
check "roundabout: declared as a roundabout of four ring edges" \
  "grep -q '<roundabout nodes=\"' $nets/roundabout.net.xml && [[ \$(count roundabout '<edge id=\"ring_') -eq 4 ]]"
check "lane_change: three lanes" "[[ \$(count lane_change '<lane id=\"road_[0-2]\"') -eq 3 ]]"
check "coordinates are kept (no offset)" "grep -q 'netOffset=\"0.00,0.00\"' $nets/four_way.net.xml"
echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
