# Defaults of the recorder node (rosbag2 bag, MCAP storage).
/**:
  ros__parameters:
    path: bag                 # bag directory to create (must not exist)
    topics: ['']              # '' records every topic discovered
    discovery_period_s: 0.2   # graph polling period [s]
    depth: 1000               # subscription queue depth
    diagnostics_period_s: 1.0  # recording state on /diagnostics [s]
