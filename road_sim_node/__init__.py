"""The simulator node: highway-env intersection and roundabout behind a lock-step ROS 2 interface."""
