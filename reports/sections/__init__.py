"""The report's sections, one module each: its data, its figure and its table."""

import matplotlib

# no display: every section draws into files, and the package runs before any section imports
# pyplot
matplotlib.use("Agg")
