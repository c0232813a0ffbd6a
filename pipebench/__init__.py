"""PipeBench core: case matrix (config), Scene model, normalized results, run wrapper."""
