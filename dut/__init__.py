"""RTL of the sampler (rtl/), its bit-exact model and the tools that build and run it."""
