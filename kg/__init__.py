"""Traffic Regulation Knowledge Graph."""
