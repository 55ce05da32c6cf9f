# Reference parameters of recorder::McapRecorder (ROS 2 parameter-file format).
recorder:
  ros__parameters:
    output: /tmp/iahrl_bag        # required: the bag directory (created; must not hold a bag)
    topics: []                    # ROS names to record; empty with no regex: every topic
    regex: ""                     # ECMAScript regex over whole topic names, e.g. "/sim/.*"
    compression: zstd             # zstd | lz4 | none (chunk compression)
    chunk_size_bytes: 1048576     # >= 1: uncompressed bytes per chunk (what a crash can lose)
    duration_s: 0.0               # >= 0: stop the container after this long (0: until stopped)
