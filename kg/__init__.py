"""ROAD's Traffic Regulation Knowledge Graph and rule-based responsibility assignment (kg/README.md)."""
