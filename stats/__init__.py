"""Offline statistics: float64 references, error bounds, discrepancy, nets, chi-square, RMSE."""
