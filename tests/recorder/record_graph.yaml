# The demo graph and a recorder in a container of its own; the launch ends when the listener has
# heard 80 pings (~4 s at 20 Hz). tests/recorder/bag_test.sh sets recorder.output.
containers:
  - name: demo
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}
      - {plugin: demo::Listener, name: listener, params: {expect: 80}}
  - name: rec
    components:
      - plugin: recorder::McapRecorder
        name: recorder
        params: {output: /tmp/unset, chunk_size_bytes: 4096, compression: zstd}
