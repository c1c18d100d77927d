"""Request items and sequences that drive the environment."""
