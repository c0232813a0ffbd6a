"""DEM contact verification (YADE, LAMMPS granular, DPMFoam against Hertz): the impact model
the adapters share (`contact`) and the orchestration of one code's sweep (`run`)."""
