# The component framework (container, loader, executor, bringup, ROS 2 graph presence) lands here.
