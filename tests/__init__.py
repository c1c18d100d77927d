"""Tests: models, RTL against model, accuracy bounds, synthesis smoke."""
