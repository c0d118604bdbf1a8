"""Mission launcher, process management, bag recorder/player and report."""
