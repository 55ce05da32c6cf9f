# Reference parameters of eval::Metrics (ROS 2 parameter-file format).
metrics:
  ros__parameters:
    episodes: 100         # > 0: episodes to evaluate before writing the results
    task: four_way        # labels for the result files and rows
    method: sumo
    output_dir: results   # created if missing
    file_stem: ""         # default <task>_<method>
    end_launch: true      # end the launch once the results are written
