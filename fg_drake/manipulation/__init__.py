"""Task-oriented manipulation: the paper's nine household tasks as scenes, primitives and physical checks."""
