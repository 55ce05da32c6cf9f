# The quick-start demo: a talker and a listener in one container. The talker publishes
# std_msgs/String on /chatter (ROS 2 tools can echo it) and a loaned iahrl_msgs/Ping on /ping;
# the listener stops the container once it has heard 10 pings.
ros_distro: jazzy
containers:
  - name: demo
    threads: 1
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: 20.0, count: 0}
      - plugin: demo::Listener
        name: listener
        params: {expect: 10}
