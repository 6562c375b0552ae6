"""GA operators, one module per kind, plus ``shade``; contracts in ``operators.base``."""
