"""World simulators: the only code that reads a scene's ground truth."""
