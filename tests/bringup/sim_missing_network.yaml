# A network file that is not there: the error names it.
# expect-exit: 1
# expect-output: network file /nonexistent/net.xml does not exist
containers:
  - name: sim
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, network_file: /nonexistent/net.xml}}
