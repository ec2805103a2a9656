"""The shared runtime under every ROAD node and command: ROS plumbing, executor choice, atomic
files, child processes. It imports only ``msgs_json`` (the contracts) and third-party packages."""
