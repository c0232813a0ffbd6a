# PipeBench case matrix (SPEC section 2, decoded from Yang et al. 2024 Table 1) and resolution
# presets. This file is data: add a case here or in a file passed with --configfile; the schema
# (workflows/schema/config.schema.yaml) states every allowed range. Interpretations of the paper
# are recorded with their reasons in references/paper_tables.yaml.
#
# Ladder levels are named L0 (coarsest), L1, ... in every preset. Resolution means:
#   openfoam: radial cells from the axis to the wall; sph: D/dp.

preset: default

smoke_cases: [newt_re20, newt_re100, newt_re500, newt_re1000, turb_re108000]

presets:
  smoke:
    openfoam:
      laminar: {ladder: [8, 16, 32], budget_s: 120, max_iterations: 20000, axial_cells: 2}
      turbulent: {ladder: [20, 40], budget_s: 300, max_iterations: 20000, axial_cells: 2, wall_grading: 10}
    sph:
      # CI-sized: Re 20 at D/dp 10 reaches its steady state within the budget and is sampled
      # for one window, Re 100 ends over_budget with its last window (lammps/README.md, "Cost"); Re 500
      # and 1000 (over_budget at this size too) and the second turbulent level are left to the
      # default preset to keep the CI inside 20 minutes
      # `schemes`: the paper's WCSPH beside it on Re 20 at D/dp 10 only, so that CI draws both
      laminar: {ladder: [10, 15], budget_s: 45, axial_spacings: 4, scheme: edac, max_sample_windows: 1,
                cases: [newt_re20, newt_re100],
                schemes: {paper: {ladder: [10], budget_s: 20, cases: [newt_re20]}}}
      # the default preset's closure, so that CI runs its plugin path
      turbulent: {ladder: [10], budget_s: 30, scheme: edac, max_sample_windows: 1, sps_damping: van_driest,
                  sps_length: nikuradse, sps_form: viscosity, wall_function: spalding_layer}
    cfd_dem:
      # CI-sized (run times per run: solver_adapters/dpmfoam/README.md); does not wait for
      # sedimentation. The budget is a cap, about twice the slowest run.
      # One laminar and one turbulent case: the CI's check of the DPMFoam adapter
      particle_laden: {ladder: [4], budget_s: 900, cases: [cs10_cmc, cs30_re7800], wall_grading: 4, section_length_R: 1.0, axial_cell_dp: 2.0, dt: 1.0e-3,
                       chunk_s: 0.3, max_chunks: 30, flux_tolerance: 0.02, window_s: 0.9, sample_every: 10,
                       settle_rate: 0.07, settle_window_s: 0.9, max_overlap_dp: 0.05, packing_seed: 1}
    sph_dem:
      # CI-sized: the laminar C_s 10 % case only; its step is the Hertz contact time / 12, so the
      # steady test, the particle height's trend and one sampled window take about 0.65 R^2/nu,
      # some 14 000 steps (130 s on a loaded core): 300 s gives it room to end ok
      # (lammps/README.md, "SPH-DEM pipe adapter")
      particle_laden: {ladder: [10], budget_s: 300, section_length_R: 1.0, scheme: paper, self_correction: suspension, cases: [cs10_cmc],
                       max_sample_windows: 1, max_overlap_dp: 0.05, flux_tolerance: 0.02, packing_seed: 1}
  default:
    openfoam:
      laminar: {ladder: [10, 20, 40, 80], budget_s: 600, max_iterations: 50000, axial_cells: 2}
      turbulent: {ladder: [20, 40, 80], budget_s: 900, max_iterations: 50000, axial_cells: 2, wall_grading: 10}
    sph:
      # the EDAC scheme (lammps/README.md, "SPH schemes"): it holds the particles ordered where
      # the paper's WCSPH disorder grows with U dp/nu; cost estimate per run: `make sph-cost`
      # the paper's WCSPH beside it where it holds and is cheap: Re 20 and 100 (U dp/nu <= 10 at
      # D/dp 10-20, minutes per run); Re 500 and 1000 cross the wall or end over budget there,
      # and D/dp 30 is the edac ladder's cost (lammps/README.md, "Particle Reynolds number")
      # coefh 0.7 (h 1.21 dp): less error than the paper's 1 at D/dp 10, at no more cost
      # (lammps/README.md, "Smoothing length"); the paper's WCSPH keeps its 1
      laminar: {ladder: [10, 15, 20, 30], budget_s: 7200, axial_spacings: 4, scheme: edac, coefh: 0.7,
                schemes: {paper: {ladder: [10, 15, 20], cases: [newt_re20, newt_re100], coefh: 1.0}}}
      # a RANS closure in place of the paper's LES: Nikuradse's mixing length, van Driest damped,
      # as an eddy viscosity, with Spalding's wall function on the first layer; it measures closer
      # to DNS and Colebrook than the LES closure, in fewer steps (lammps/README.md, "SPS length,
      # form and wall function")
      turbulent: {ladder: [10, 15, 20, 30], budget_s: 3600, scheme: edac, sps_damping: van_driest,
                  sps_length: nikuradse, sps_form: viscosity, wall_function: spalding_layer}
    cfd_dem:
      # waits for the sedimentation to level off (0.01 R/s over 5 s). The smoke cells (N = 4, about
      # d_p or larger) on a section twice as long: cells finer than d_p make the turbulent C_s 0.3
      # section need several times the liquid-alone jump (cfd_dem README)
      particle_laden: {ladder: [4], budget_s: 2400, wall_grading: 4, section_length_R: 2.0, axial_cell_dp: 2.5,
                       dt: 1.0e-3, chunk_s: 0.3, max_chunks: 300, flux_tolerance: 0.02, window_s: 3.0,
                       sample_every: 20, settle_rate: 0.01, settle_window_s: 5.0, max_overlap_dp: 0.05,
                       packing_seed: 1}
    sph_dem:
      # the paper's WCSPH (the coupling's fluid scheme); the section and developed test of cfd_dem's default;
      # hc 2 d_p: C_s 30 % holds to its developed state with it (hc 1.5 d_p passes 1 % density variation first);
      # 4 h: the settling sets the steps at every level, so D/dp 15 and 20 cost their particle count (make sph-cost)
      particle_laden: {ladder: [10, 15, 20], budget_s: 14400, section_length_R: 2.0, scheme: paper, self_correction: suspension,
                       coupling_hc_dp: 2.0,
                       settle_rate: 0.01, settle_window_s: 5.0, max_overlap_dp: 0.05, flux_tolerance: 0.02, packing_seed: 1}
  paper:
    openfoam:
      # paper mesh 1-4 mm: 5-20 cells across R; the finer levels are the harness's own
      laminar: {ladder: [20, 40, 80, 160], budget_s: 3600, max_iterations: 200000, axial_cells: 2}
      turbulent: {ladder: [40, 80, 160], budget_s: 7200, max_iterations: 200000, axial_cells: 2, wall_grading: 10}
    sph:
      # paper spacing 0.6 mm: D/dp = 67 (a cost-model point), the paper's WCSPH
      laminar: {ladder: [15, 20, 30, 67], budget_s: 86400, axial_spacings: 4, scheme: paper}
      turbulent: {ladder: [15, 20, 30, 67], budget_s: 86400, scheme: paper}
    cfd_dem:
      # N = 4 stays: finer O-grids put cells below d_p (default's note); longer section and window
      particle_laden: {ladder: [4], budget_s: 86400, wall_grading: 4, section_length_R: 4.0, axial_cell_dp: 2.5,
                       dt: 1.0e-3, chunk_s: 0.5, max_chunks: 1000, flux_tolerance: 0.02, window_s: 10.0,
                       sample_every: 20, settle_rate: 0.005, settle_window_s: 10.0, max_overlap_dp: 0.05,
                       packing_seed: 1}
    sph_dem:
      # paper spacing 0.6 mm (D/dp 67) is a cost-model point
      particle_laden: {ladder: [20, 30, 67], budget_s: 86400, section_length_R: 4.0, scheme: paper, self_correction: suspension,
                       settle_rate: 0.005, settle_window_s: 10.0, max_overlap_dp: 0.05, flux_tolerance: 0.02, packing_seed: 1}

cases:
  # Fig 6: laminar Newtonian, water, U = Re mu / (rho D)
  newt_re20:   {family: laminar_newtonian, figure: fig06, fluid: {rho: 1000, mu: 1.0e-3}, U: 0.0005, solvers: [openfoam, sph]}
  newt_re100:  {family: laminar_newtonian, figure: fig06, fluid: {rho: 1000, mu: 1.0e-3}, U: 0.0025, solvers: [openfoam, sph]}
  newt_re500:  {family: laminar_newtonian, figure: fig06, fluid: {rho: 1000, mu: 1.0e-3}, U: 0.0125, solvers: [openfoam, sph]}
  newt_re1000: {family: laminar_newtonian, figure: fig06, fluid: {rho: 1000, mu: 1.0e-3}, U: 0.025, solvers: [openfoam, sph]}
  # Fig 7: power law, K = 0.02 Pa s^n, U = 0.135 m/s
  pl_n06: {family: laminar_power_law, figure: fig07, fluid: {rho: 1000, K: 0.02, n: 0.6}, U: 0.135, solvers: [openfoam, sph]}
  pl_n08: {family: laminar_power_law, figure: fig07, fluid: {rho: 1000, K: 0.02, n: 0.8}, U: 0.135, solvers: [openfoam, sph]}
  pl_n10: {family: laminar_power_law, figure: fig07, fluid: {rho: 1000, K: 0.02, n: 1.0}, U: 0.135, solvers: [openfoam, sph]}
  pl_n12: {family: laminar_power_law, figure: fig07, fluid: {rho: 1000, K: 0.02, n: 1.2}, U: 0.135, solvers: [openfoam, sph]}
  pl_n14: {family: laminar_power_law, figure: fig07, fluid: {rho: 1000, K: 0.02, n: 1.4}, U: 0.135, solvers: [openfoam, sph]}
  # Fig 8: Bingham, plastic viscosity 0.2 Pa s; U linear in tau_y between Table 1's endpoints
  bingham_ty1: {family: laminar_bingham, figure: fig08, fluid: {rho: 1000, K: 0.2, n: 1, tau_y: 1}, U: 0.036, solvers: [openfoam, sph]}
  bingham_ty3: {family: laminar_bingham, figure: fig08, fluid: {rho: 1000, K: 0.2, n: 1, tau_y: 3}, U: 0.094, solvers: [openfoam, sph]}
  bingham_ty5: {family: laminar_bingham, figure: fig08, fluid: {rho: 1000, K: 0.2, n: 1, tau_y: 5}, U: 0.152, solvers: [openfoam, sph]}
  bingham_ty7: {family: laminar_bingham, figure: fig08, fluid: {rho: 1000, K: 0.2, n: 1, tau_y: 7}, U: 0.210, solvers: [openfoam, sph]}
  # Fig 9: Herschel-Bulkley, K = 0.2, tau_y = 3 Pa, U such that r_p/R = 0.30 (tau_w = 10 Pa)
  hb_n06: {family: laminar_hb, figure: fig09, fluid: {rho: 1000, K: 0.2, n: 0.6, tau_y: 3.0}, U: 1.328, solvers: [openfoam, sph]}
  hb_n08: {family: laminar_hb, figure: fig09, fluid: {rho: 1000, K: 0.2, n: 0.8, tau_y: 3.0}, U: 0.339, solvers: [openfoam, sph]}
  hb_n10: {family: laminar_hb, figure: fig09, fluid: {rho: 1000, K: 0.2, n: 1.0, tau_y: 3.0}, U: 0.151, solvers: [openfoam, sph]}
  hb_n12: {family: laminar_hb, figure: fig09, fluid: {rho: 1000, K: 0.2, n: 1.2, tau_y: 3.0}, U: 0.088, solvers: [openfoam, sph]}
  hb_n14: {family: laminar_hb, figure: fig09, fluid: {rho: 1000, K: 0.2, n: 1.4, tau_y: 3.0}, U: 0.060, solvers: [openfoam, sph]}
  # Fig 10: turbulent Newtonian, 36 wt% sugar solution (Re 4500-12000) and water (Re 108000)
  turb_re4500:   {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1143, mu: 4.3e-3}, U: 0.42323, solvers: [openfoam, sph]}
  turb_re7800:   {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1143, mu: 4.3e-3}, U: 0.73359, solvers: [openfoam, sph]}
  turb_re12000:  {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1143, mu: 4.3e-3}, U: 1.12861, solvers: [openfoam, sph]}
  turb_re108000: {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1000, mu: 1.0e-3}, U: 2.7, solvers: [openfoam, sph]}
  # k-omega SST at the two k-epsilon Reynolds numbers (OpenFOAM only)
  # the paper's k-omega SST at Re 4500 and 7800, where the default is now Lien-Leschziner
  turb_re4500_sst:   {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1143, mu: 4.3e-3}, U: 0.42323, turbulence_model: kOmegaSST, solvers: [openfoam]}
  turb_re7800_sst:   {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1143, mu: 4.3e-3}, U: 0.73359, turbulence_model: kOmegaSST, solvers: [openfoam]}
  turb_re12000_sst:  {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1143, mu: 4.3e-3}, U: 1.12861, turbulence_model: kOmegaSST, solvers: [openfoam]}
  turb_re108000_sst: {family: turbulent_newtonian, figure: fig10, fluid: {rho: 1000, mu: 1.0e-3}, U: 2.7, turbulence_model: kOmegaSST, solvers: [openfoam]}
  # wedge against the 3D O-grid (target mesh_agreement); no figure of their own. The O-grids,
  # the largest single-phase meshes, run on two MPI ranks
  newt_re100_ogrid:   {family: laminar_newtonian, fluid: {rho: 1000, mu: 1.0e-3}, U: 0.0025, mesh: ogrid, openfoam_ranks: 2, solvers: [openfoam]}
  turb_re12000_ogrid: {family: turbulent_newtonian, fluid: {rho: 1143, mu: 4.3e-3}, U: 1.12861, turbulence_model: kOmegaSST, mesh: ogrid, openfoam_ranks: 2, solvers: [openfoam]}
  # stability map base case (no figure): Bingham at U 0.0436 m/s, plug r_p/R 0.8 at tau_y 20 Pa
  stab_bingham_u0436: {family: laminar_bingham, fluid: {rho: 1000, K: 0.2, n: 1, tau_y: 20}, U: 0.0436, solvers: [openfoam]}
  # Fig 11: laminar particle-laden, 0.8 wt% CMC (power law n = 0.89), alginate d_p 4 mm
  cs10_cmc: {family: particle_laden_laminar, figure: fig11, fluid: {rho: 1000, K: 0.2, n: 0.89},
             particles: {d_p: 0.004, rho_s: 1014, C_s: 0.10}, U: 0.056, solvers: [cfd_dem, sph_dem]}
  cs30_cmc: {family: particle_laden_laminar, figure: fig11, fluid: {rho: 1000, K: 0.2, n: 0.89},
             particles: {d_p: 0.004, rho_s: 1014, C_s: 0.30}, U: 0.083, solvers: [cfd_dem, sph_dem]}
  # Figs 12-13: turbulent particle-laden, sugar solution, C_s = 30 vol%
  cs30_re7800: {family: particle_laden_turbulent, figure: fig12, fluid: {rho: 1143, mu: 0.0043},
                particles: {d_p: 0.004, rho_s: 1165, C_s: 0.30}, U: 0.74, solvers: [cfd_dem, sph_dem]}
  cs30_re4500: {family: particle_laden_turbulent, figure: fig13, fluid: {rho: 1143, mu: 0.0043},
                particles: {d_p: 0.004, rho_s: 1165, C_s: 0.30}, U: 0.42, solvers: [cfd_dem, sph_dem]}

# DEM verification (issue 6): head-on impact sweeps per code against Hertz theory, and YADE
# packings of the pipe section. A sweep runs the paper point (E 400 kPa, e 0.75, v 0.5 m/s), then
# each listed value of one parameter with the others at the paper point, or the full grid.
# Oblique wall impacts (friction 0.4, full sliding: v_t/v_n > 3.5 mu (1 + e)) run on their grid.
dem:
  smoke:
    contact: {codes: [yade, lammps, openfoam], scenes: [pair, wall], E: [4.0e+5, 1.0e+9],
              e: [0.1, 0.99, 1.0], v: [0.01, 1.0], full_grid: false, budget_s: 300,
              oblique: {E: [4.0e+5], e: [0.75], v_n: [0.1], vt_over_vn: [4.0]}}
    packings: {C_s: [0.10, 0.30], L: 0.02, seeds: [1], settle_s: 0.0}
  default:
    contact: {codes: [yade, lammps, openfoam], scenes: [pair, wall], E: [4.0e+5, 1.0e+7, 1.0e+9],
              e: [0.1, 0.5, 0.75, 0.99, 1.0], v: [0.01, 0.1, 1.0], full_grid: true, budget_s: 1800,
              oblique: {E: [4.0e+5, 1.0e+9], e: [0.5, 0.75, 1.0], v_n: [0.1, 1.0], vt_over_vn: [4.0, 8.0]}}
    packings: {C_s: [0.10, 0.30, 0.50], L: 0.04, seeds: [1], settle_s: 0.0}

# Stability map (SPEC section 6, target `stability`): each point runs one solver on a base case
# with one parameter set (parameters: workflows/schema/config.schema.yaml, stability_point);
# `settings` per solver go over the preset's regime settings of that solver's points. dt_factor
# is the step over the one the bounds give (SPH: acoustic, viscous, body force; CFD-DEM: the
# fluid step). `expect: unstable` marks the smoke subset's deliberately unstable points.
stability:
  smoke:
    # CI-sized: one coarse level, budgets of seconds; the runs are stable until their budget
    # (over_budget) or trip a check (unstable)
    settings:
      openfoam: {ladder: [8], budget_s: 60}
      sph: {ladder: [10], budget_s: 8, max_sample_windows: 1}
      cfd_dem: {budget_s: 60, max_chunks: 1, chunk_s: 0.06, window_s: 0.06, sample_every: 6,
                settle_window_s: 0.06}
      sph_dem: {budget_s: 15, max_sample_windows: 1}
    points:
      openfoam_n04: {solver: openfoam, case: pl_n06, parameter: n, value: 0.4}
      sph_dt1: {solver: sph, case: newt_re100, parameter: dt_factor, value: 1.0}
      # twice the acoustic bound: the density variation passes 1 % within the first check
      sph_dt2: {solver: sph, case: newt_re100, parameter: dt_factor, value: 2.0, expect: unstable}
      cfd_dem_dt1: {solver: cfd_dem, case: cs10_cmc, parameter: dt_factor, value: 1.0}
      # contacts 100 times softer than the paper's 400 kPa: overlap past 5 % of d_p
      cfd_dem_e4k: {solver: cfd_dem, case: cs30_re7800, parameter: E, value: 4.0e+3, expect: unstable}
      # three times the contact bound, up to which c0 is stiffened: the density variation passes 1 %
      # within the first checks
      sph_dem_dt3: {solver: sph_dem, case: cs10_cmc, parameter: dt_factor, value: 3.0, expect: unstable}
  default:
    settings:
      openfoam: {ladder: [20], budget_s: 600}
      sph: {ladder: [10], budget_s: 1800}
      cfd_dem: {budget_s: 1200, max_chunks: 20}
      sph_dem: {ladder: [10], budget_s: 1800, section_length_R: 1.0}
    points:
      # SPH-DEM: the step over the contact bound, which sets it
      sph_dem_dt05: {solver: sph_dem, case: cs10_cmc, parameter: dt_factor, value: 0.5}
      sph_dem_dt1: {solver: sph_dem, case: cs10_cmc, parameter: dt_factor, value: 1.0}
      sph_dem_dt15: {solver: sph_dem, case: cs10_cmc, parameter: dt_factor, value: 1.5}
      sph_dem_dt2: {solver: sph_dem, case: cs10_cmc, parameter: dt_factor, value: 2.0}
      # the step at 0.5-2 times the bounds' step (SPH: acoustic-bound Newtonian, viscous-bound Bingham)
      sph_newt_dt05: {solver: sph, case: newt_re100, parameter: dt_factor, value: 0.5}
      sph_newt_dt1: {solver: sph, case: newt_re100, parameter: dt_factor, value: 1.0}
      sph_newt_dt15: {solver: sph, case: newt_re100, parameter: dt_factor, value: 1.5}
      sph_newt_dt2: {solver: sph, case: newt_re100, parameter: dt_factor, value: 2.0}
      sph_bingham_dt05: {solver: sph, case: bingham_ty5, parameter: dt_factor, value: 0.5}
      sph_bingham_dt1: {solver: sph, case: bingham_ty5, parameter: dt_factor, value: 1.0}
      sph_bingham_dt15: {solver: sph, case: bingham_ty5, parameter: dt_factor, value: 1.5}
      sph_bingham_dt2: {solver: sph, case: bingham_ty5, parameter: dt_factor, value: 2.0}
      cfd_dem_dt05: {solver: cfd_dem, case: cs30_re7800, parameter: dt_factor, value: 0.5}
      cfd_dem_dt1: {solver: cfd_dem, case: cs30_re7800, parameter: dt_factor, value: 1.0}
      cfd_dem_dt15: {solver: cfd_dem, case: cs30_re7800, parameter: dt_factor, value: 1.5}
      cfd_dem_dt2: {solver: cfd_dem, case: cs30_re7800, parameter: dt_factor, value: 2.0}
      # Papanastasiou m of the paper's eq. 16 (SPH)
      sph_m10: {solver: sph, case: bingham_ty5, parameter: hbp_m, value: 10}
      sph_m100: {solver: sph, case: bingham_ty5, parameter: hbp_m, value: 100}
      sph_m1000: {solver: sph, case: bingham_ty5, parameter: hbp_m, value: 1000}
      sph_m10000: {solver: sph, case: bingham_ty5, parameter: hbp_m, value: 10000}
      # yield stress up to 20 Pa at U 0.0436 m/s (K 0.2): r_p/R 0.8 at 20 Pa
      openfoam_ty5: {solver: openfoam, case: stab_bingham_u0436, parameter: tau_y, value: 5}
      openfoam_ty10: {solver: openfoam, case: stab_bingham_u0436, parameter: tau_y, value: 10}
      openfoam_ty20: {solver: openfoam, case: stab_bingham_u0436, parameter: tau_y, value: 20}
      sph_ty5: {solver: sph, case: stab_bingham_u0436, parameter: tau_y, value: 5}
      sph_ty10: {solver: sph, case: stab_bingham_u0436, parameter: tau_y, value: 10}
      sph_ty20: {solver: sph, case: stab_bingham_u0436, parameter: tau_y, value: 20}
      # power law n 0.4 and 1.6 (K 0.02, U 0.135)
      openfoam_n04: {solver: openfoam, case: pl_n06, parameter: n, value: 0.4}
      openfoam_n16: {solver: openfoam, case: pl_n06, parameter: n, value: 1.6}
      sph_n04: {solver: sph, case: pl_n06, parameter: n, value: 0.4}
      sph_n16: {solver: sph, case: pl_n06, parameter: n, value: 1.6}
      # Newtonian Re 20 (slow development) and Re 108000 (expected to fail, per the paper) in SPH
      sph_re20: {solver: sph, case: newt_re20, parameter: Re, value: 20}
      sph_re108000: {solver: sph, case: turb_re108000, parameter: Re, value: 108000}
      # DEM: E 400 kPa to 1 GPa, restitution 0.1 and 0.99, C_s up to 50 %, density ratio 1.0 and 2.5
      cfd_dem_e4e5: {solver: cfd_dem, case: cs30_re7800, parameter: E, value: 4.0e+5}
      cfd_dem_e1e7: {solver: cfd_dem, case: cs30_re7800, parameter: E, value: 1.0e+7}
      cfd_dem_e1e9: {solver: cfd_dem, case: cs30_re7800, parameter: E, value: 1.0e+9}
      cfd_dem_rest01: {solver: cfd_dem, case: cs30_re7800, parameter: e, value: 0.1}
      cfd_dem_rest099: {solver: cfd_dem, case: cs30_re7800, parameter: e, value: 0.99}
      cfd_dem_cs10: {solver: cfd_dem, case: cs30_re7800, parameter: C_s, value: 0.1}
      cfd_dem_cs30: {solver: cfd_dem, case: cs30_re7800, parameter: C_s, value: 0.3}
      cfd_dem_cs50: {solver: cfd_dem, case: cs30_re7800, parameter: C_s, value: 0.5}
      cfd_dem_rho10: {solver: cfd_dem, case: cs30_re7800, parameter: density_ratio, value: 1.0}
      cfd_dem_rho25: {solver: cfd_dem, case: cs30_re7800, parameter: density_ratio, value: 2.5}
