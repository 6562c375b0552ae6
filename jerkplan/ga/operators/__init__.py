"""GA operators: one module per kind, plus ``lshade`` and ``cma``; contracts in ``base``."""
