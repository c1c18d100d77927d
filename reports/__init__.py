"""HTML reports built from run outputs (issue 4)."""
