"""Float64 references and the checkers that compare the DUT against them."""
