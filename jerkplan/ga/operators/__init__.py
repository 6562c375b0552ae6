"""ga/operators."""
