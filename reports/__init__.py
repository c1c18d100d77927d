"""HTML reports built from run outputs."""
