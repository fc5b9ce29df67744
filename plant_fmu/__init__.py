"""FiveBar plant FMU: model, FMI layers, generator tools, tests (see README.md)."""
