"""GA operators, one module per kind; contracts in :mod:`jerkplan.ga.operators.base`."""
