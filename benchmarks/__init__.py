"""``make bench``: speed goals of the issues, each measured as a ratio against a baseline in the same run."""
