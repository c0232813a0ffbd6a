# Yang, Lian, Savari, Barigou, Chem. Eng. Sci. 288 (2024) 119788 (CC BY): Tables 1-3 as data.
# The tables came through text extraction garbled; values below follow ../shared/SPEC.md, which
# decodes them. Every interpretation the project made is listed under `interpretations` with its
# reason, so a reader can change it (the case matrix itself is workflows/config/config.yaml).
source: "Yang et al. 2024, Chem. Eng. Sci. 288, 119788, doi:10.1016/j.ces.2023.119788"

table1:  # experimental and simulation conditions
  pipe: {D_m: 0.040, length_m: 4.0, measurement_station_m: 3.0}
  laminar_newtonian: {fluid: water, rho: 1000, mu: 1.0e-3, U_range: [0.0005, 0.025], Re_range: [20, 1000]}
  laminar_power_law: {K: 0.02, tau_y: 0, n_range: [0.6, 1.4], U_range: [0.13, 0.14], Re_printed: 100}
  laminar_bingham: {K: 0.2, tau_y_range: [1, 7], n: 1, U_range: [0.036, 0.21], Re_printed: 100}
  laminar_hb: {K: 0.2, tau_y: 3, n_range: [0.6, 1.4], U_range: [0.061, 1.35], Re_printed: 100}
  turbulent_newtonian: {U_range: [0.42, 2.9], Re_range: [4500, 108000]}
  particle_laden_laminar: {d_p_mm: 4.0, rho_s: 1014, rho_l: 1000, rho_r: 1.014, C_s_vol_pct: [10, 30],
                           U: [0.056, 0.083], Re: 14, fluid: "0.8 wt% CMC, n = 0.89"}
  particle_laden_turbulent: {d_p_mm: 4.0, rho_s: 1165, rho_l: 1143, rho_r: 1.02, C_s_vol_pct: 30,
                             mu: 0.0043, U: 0.74, Re: 7800}

table2:  # modelling parameters, CFD-DEM and SPH-DEM
  youngs_modulus_kPa: {cfd_dem: 400, sph_dem: 400}
  poisson_ratio: {cfd_dem: 0.5, sph_dem: 0.5}
  restitution: {cfd_dem: 0.75, sph_dem: 0.75}
  friction: {cfd_dem: 0.4, sph_dem: 0.4}
  sph_particle_spacing_m: 0.0006
  overlap_distance: {cfd_dem: "0.02 d_p", sph_dem: "0.5 s_p"}
  dem_time_step_s: {cfd_dem: 1.0e-4, sph_dem: 5.0e-6}
  papanastasiou_m: 10
  power_law_index: 0.89
  cfd_mesh_size_m: [0.001, 0.004]
  kernel: Wendland
  smoothing_length: "h = coefh * sqrt(3) * s_p (extraction reads 0.1*sqrt(3)*sp; coefh default 1.0)"
  liquid_time_step_s: {cfd_dem: 1.0e-3, sph_dem: 5.0e-6}

table3:  # illustrative computational cost, 12 Xeon Silver 4214 cores + RTX 2080
  hardware: "12 CPU cores (Intel Xeon Silver 4214) + NVIDIA GeForce RTX 2080"
  single_phase:   # Re = 100, section 5.1.1
    cfd_dem: {elements: 228456, cpu_h: 0.05, cpu_gpu_h: 0.03}
    sph_dem: {elements: 533019, cpu_h: 12.6, cpu_gpu_h: 0.4}
  particle_laden:  # C_s = 30 vol%, section 5.3.1
    cfd_dem: {elements: 255592, cpu_h: 23.6, cpu_gpu_h: 19.7}
    sph_dem: {elements: 795488, cpu_h: 372, cpu_gpu_h: 127}

interpretations:
  - what: "Bingham U for tau_y = 3 and 5 Pa"
    choice: "0.094 and 0.152 m/s, linear in tau_y between Table 1's endpoints 0.036 (1 Pa) and 0.210 (7 Pa)"
    why: "Table 1 prints only the range; SPEC section 2"
  - what: "Herschel-Bulkley U per n"
    choice: "U such that the plug radius r_p/R = 0.30 (tau_w = 10 Pa): 1.328, 0.339, 0.151, 0.088, 0.060 m/s"
    why: "reproduces Table 1's range 0.061-1.35 m/s; SPEC section 2"
  - what: "Reynolds numbers of non-Newtonian laminar cases"
    choice: "Metzner-Reed for power law; rho U D / mu_app,w (apparent viscosity at the wall) for yield-stress fluids"
    why: "the printed Re = 100 follows from no standard definition; laminar profiles do not depend on Re"
  - what: "Kernel smoothing length coefficient"
    choice: "coefh is a parameter, default 1.0"
    why: "the extraction reads 0.1*sqrt(3)*sp, which is too small for a Wendland kernel to have neighbours"
  - what: "Driving"
    choice: "axially periodic sections driven to the bulk velocity U instead of a 4 m pipe"
    why: "fully developed flow at the 3 m station; the paper's SPH did the same"

# The paper's verdict per figure and method (its section 5 text, shortened), beside which the
# report's first page puts this project's measured error; solver: the harness's method for it.
paper_results:
  verdict_rms_error: {agrees: 0.03, deviates: 0.10}  # RMS profile error over U: green / amber / red beyond
  fig06:
    openfoam: {method: CFD, result: "excellent adherence to the parabolic profiles, Re 20-1000"}
    sph: {method: SPH, result: "very good agreement; minor overestimation near the wall (approximate no-slip)"}
  fig07:
    openfoam: {method: CFD, result: "excellent, matches theory across almost the whole section, n 0.6-1.4"}
    sph: {method: SPH, result: "very good in the centre, significant deviations near the wall"}
  fig08:
    openfoam: {method: CFD, result: "excellent agreement, tau_y 1-7 Pa, plug region included"}
    sph: {method: SPH, result: "excellent in the plug; underestimates the velocity near the wall"}
  fig09:
    openfoam: {method: CFD, result: "excellent accuracy, n 0.6-1.4"}
    sph: {method: SPH, result: "excellent accuracy, n 0.6-1.4"}
  fig10:
    openfoam: {method: CFD, result: "coincides with the 1/7 power law and PEPT (Re 4500-108000)"}
    sph: {method: SPH, result: "good at Re 4500; deviations in the wall region at higher Re"}
  fig11:
    cfd_dem: {method: CFD-DEM, result: "velocity reasonable; particle distribution wrong at 10 vol% (too symmetric), good at 30 vol%"}
    sph_dem: {method: SPH-DEM, result: "particle velocity and concentration good at 10 and 30 vol%"}
  fig12:
    cfd_dem: {method: CFD-DEM, result: "close match with PEPT: liquid, particle velocity and concentration"}
    sph_dem: {method: SPH-DEM, result: "particles good; liquid velocity deviates significantly away from the core"}
  fig13:
    cfd_dem: {method: CFD-DEM, result: "compared with SPH-DEM only (no PEPT); the two agree better than at Re 7800"}
    sph_dem: {method: SPH-DEM, result: "compared with CFD-DEM only (no PEPT)"}
