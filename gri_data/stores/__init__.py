"""Dataset stores: MCAP and LeRobot v3 behind one interface."""
