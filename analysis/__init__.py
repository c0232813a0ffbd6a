"""Analysis layer: binning identical for every source, errors against references, figures and
tables. Works on normalized result Datasets only; never knows which solver made one."""
