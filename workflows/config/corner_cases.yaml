# Corner cases of issue 3 nobody listed: yield-stress plugs of 0.6 and 0.8 R and the ends of
# the n range 0.4-1.6 (run: snakemake custom --configfile workflows/config/corner_cases.yaml).
# U from references.laminar.hb_bulk_velocity at tau_w = tau_y / (r_p/R), K = 0.2 Pa s^n, tau_y = 3 Pa;
# the power-law cases take Fig 7's fluid (K = 0.02) at n = 0.4 and 1.6.
cases:
  bingham_rp06: {family: laminar_bingham, fluid: {rho: 1000, K: 0.2, n: 1.0, tau_y: 3.0}, U: 0.0304, solvers: [openfoam]}  # r_p = 0.6 R
  bingham_rp08: {family: laminar_bingham, fluid: {rho: 1000, K: 0.2, n: 1.0, tau_y: 3.0}, U: 0.00655, solvers: [openfoam]}  # r_p = 0.8 R
  hb_n04_rp06: {family: laminar_hb, fluid: {rho: 1000, K: 0.2, n: 0.4, tau_y: 3.0}, U: 0.603653, solvers: [openfoam]}  # r_p = 0.6 R
  hb_n04_rp08: {family: laminar_hb, fluid: {rho: 1000, K: 0.2, n: 0.4, tau_y: 3.0}, U: 0.0284564, solvers: [openfoam]}  # r_p = 0.8 R
  hb_n16_rp06: {family: laminar_hb, fluid: {rho: 1000, K: 0.2, n: 1.6, tau_y: 3.0}, U: 0.0151316, solvers: [openfoam]}  # r_p = 0.6 R
  hb_n16_rp08: {family: laminar_hb, fluid: {rho: 1000, K: 0.2, n: 1.6, tau_y: 3.0}, U: 0.00481353, solvers: [openfoam]}  # r_p = 0.8 R
  pl_n04: {family: laminar_power_law, fluid: {rho: 1000, K: 0.02, n: 0.4}, U: 0.135, solvers: [openfoam]}
  pl_n16: {family: laminar_power_law, fluid: {rho: 1000, K: 0.02, n: 1.6}, U: 0.135, solvers: [openfoam]}
