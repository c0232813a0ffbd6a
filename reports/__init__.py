"""Report building: the Snakemake report of every figure and table, with rst captions."""
