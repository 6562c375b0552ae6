"""Problem files: YAML with lines, a strict schema, safe pi expressions, resolution to a Problem."""
