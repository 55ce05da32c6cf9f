#!/usr/bin/env bash
# Bags checked by independent readers, crash safety, and bad input.
# usage: bag_test.sh IAHRL SOURCE_DIR NPM_DIR   (ROS_DOMAIN_ID, ROS_LOCALHOST_ONLY from ctest)
set -u
iahrl=$1 src=$2 npm_dir=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

# 0. The readers: installed beforehand by the quick start's test step (tools/quickstart.sh test,
#    pinned by tests/recorder/npm/package-lock.json); this test only uses what is on disk.
if [[ ! -d "$npm_dir/node_modules/@mcap/core" || ! -d "$npm_dir/node_modules/@foxglove/rosmsg2-serialization" ]]; then
  echo "FAIL: the MCAP readers are not installed in $npm_dir: run tools/quickstart.sh test, whose"
  echo "install step puts them there (pinned by tests/recorder/npm/package-lock.json)"
  exit 1
fi
cp "$src/tests/recorder/npm/read_bag.cjs" "$npm_dir/"
reader() { node "$npm_dir/read_bag.cjs" "$@"; }

# 1. A real graph run, recorded by a recorder container, read by @mcap/core + rosmsg2.
bag=$work/graph_bag
if "$iahrl" launch "$src/tests/recorder/record_graph.yaml" --set "recorder.output=$bag" \
     > "$work/launch.log" 2>&1; then ok "recorded the demo graph"; else
  bad "launch of the recording graph"; tail -20 "$work/launch.log"; fi
[[ -f $bag/metadata.yaml ]] && ok "metadata.yaml written" || bad "no metadata.yaml"
if reader "$bag/graph_bag_0.mcap" indexed 20; then ok "independent indexed reader"; else
  bad "independent indexed reader"; fi
count=$("$iahrl" bag info "$bag" | sed -n 's/^Messages: *//p')
/usr/bin/python3 - "$bag/metadata.yaml" "$count" <<'PY' && ok "metadata.yaml is rosbag2 v8 (hashes, distro) and agrees" || bad "metadata.yaml"
import sys, yaml
info = yaml.safe_load(open(sys.argv[1]))["rosbag2_bagfile_information"]
assert info["version"] == 8 and info["storage_identifier"] == "mcap", info
import os
assert info["ros_distro"] == (os.environ.get("ROS_DISTRO") or "jazzy"), info
assert info["custom_data"] in ({}, None), info
hashes = {t["topic_metadata"]["type"]: t["topic_metadata"]["type_description_hash"]
          for t in info["topics_with_message_count"]}
# std_msgs/msg/String's RIHS01 hash as Jazzy's rosidl computes it (tests/interfaces)
assert hashes.get("std_msgs/msg/String") == \
    "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18", hashes
assert all(h.startswith("RIHS01_") and len(h) == 71 for h in hashes.values()), hashes
assert info["message_count"] == int(sys.argv[2]), (info["message_count"], sys.argv[2])
assert sum(t["message_count"] for t in info["topics_with_message_count"]) == info["message_count"]
names = {t["topic_metadata"]["name"] for t in info["topics_with_message_count"]}
assert {"/chatter", "/ping"} <= names, names
yaml.safe_load(info["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"])
PY

# 2. kill -9 mid-recording: readable up to the last chunk; reindex restores the summary.
"$iahrl" launch "$src/bringup/talker_listener.yaml" --set listener.expect=0 > "$work/demo.log" 2>&1 &
demo=$!
killed=$work/killed
"$iahrl" bag record "$killed" --chunk-size 2048 > "$work/rec.log" 2>&1 &
rec=$!
sleep 4
kill -9 $rec; wait $rec 2>/dev/null
"$iahrl" bag info "$killed" > "$work/info1.txt" 2>&1
grep -q "Summary: *missing" "$work/info1.txt" && ok "after kill -9 the summary is missing" ||
  { bad "bag info after kill -9"; cat "$work/info1.txt"; }
before=$(sed -n 's/^Messages: *//p' "$work/info1.txt")
[[ ${before:-0} -gt 0 ]] && ok "after kill -9, $before messages are readable" || bad "no messages after kill -9"
reader "$killed/killed_0.mcap" stream 5 > "$work/stream.txt" && ok "independent stream reader reads the cut file" ||
  { bad "stream reader on the cut file"; cat "$work/stream.txt"; }
"$iahrl" bag reindex "$killed" && ok "reindex" || bad "reindex"
"$iahrl" bag info "$killed" > "$work/info2.txt" 2>&1
grep -q "Summary: *intact" "$work/info2.txt" && ok "reindex restored the summary" || bad "summary after reindex"
after=$(sed -n 's/^Messages: *//p' "$work/info2.txt")
[[ "$after" == "$before" ]] && ok "reindex kept all $after messages" || bad "reindex kept $after of $before"
reader "$killed/killed_0.mcap" indexed 5 > "$work/indexed.txt" && ok "independent indexed reader after reindex" ||
  { bad "indexed reader after reindex"; cat "$work/indexed.txt"; }

# 3. A full disk mid-recording: a clear error, and the file keeps its completed chunks.
full=$work/full
( trap '' XFSZ; ulimit -f 24; exec "$iahrl" bag record "$full" --chunk-size 2048 ) > "$work/full.log" 2>&1
rc=$?
[[ $rc -ne 0 ]] && grep -q "recording failed: .*write failed: File too large" "$work/full.log" &&
  ok "a full disk stops the recorder with the reason (exit $rc)" || { bad "full disk"; tail -5 "$work/full.log"; }
"$iahrl" bag info "$full" > "$work/info3.txt" 2>&1 && grep -qE "^Messages: *[1-9]" "$work/info3.txt" &&
  ok "the file cut by the full disk is readable" || { bad "file after full disk"; cat "$work/info3.txt"; }

kill -INT $demo; wait $demo   # from here on only the player publishes /ping

# 4. Play the bag into a live listener: the recording drives a graph again.
# (--loop until the echo is done: a player that ended after one pass of about 2 s was sometimes
# gone before the echo's participant had discovered it, 1 CI run in 3)
"$iahrl" bag play "$bag" --topics /ping --rate 4 --loop > "$work/play.log" 2>&1 &
play=$!
"$iahrl" topic echo /ping --count 3 --timeout 15 > "$work/echo.txt" 2>&1 &&
  grep -q "^seq: " "$work/echo.txt" && ok "bag play publishes the recorded pings into a live graph" ||
  { bad "bag play"; cat "$work/echo.txt" "$work/play.log"; }
kill -INT $play; wait $play
grep -q "^played [1-9]" "$work/play.log" && ok "$(tail -1 "$work/play.log")" || bad "play log"

# 5. Bad input gets a clear error.
"$iahrl" bag record /proc/iahrl_no_such/bag --duration 1 > "$work/unwritable.log" 2>&1
[[ $? -ne 0 ]] && grep -q "cannot create" "$work/unwritable.log" && ok "an unwritable path is a clear error" ||
  { bad "unwritable path"; cat "$work/unwritable.log"; }
printf 'not an mcap file at all' > "$work/bad.mcap"
"$iahrl" bag info "$work/bad.mcap" 2>&1 | grep -q "not an MCAP file (bad magic)" && ok "wrong magic" || bad "wrong magic"
head -c 8 "$bag/graph_bag_0.mcap" > "$work/magic_only.mcap"
"$iahrl" bag info "$work/magic_only.mcap" 2>&1 | grep -q "no header record" && ok "truncated after the magic" ||
  bad "truncated after the magic"
"$iahrl" bag info "$work/nothing_here" 2>&1 | grep -q "no such bag" && ok "a missing bag" || bad "missing bag"

[[ $fail -eq 0 ]] && echo "bag test passed" || echo "bag test FAILED"
exit $fail
