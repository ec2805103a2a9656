"""ROAD graph tooling: CLI, launcher, topic tools, benchmarks."""
