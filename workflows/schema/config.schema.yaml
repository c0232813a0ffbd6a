$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  PipeBench configuration: the case matrix (SPEC section 2) and the resolution presets.
  Every bound here is a physical or numerical limit the harness can honour; a value outside it
  stops the workflow before anything runs.
type: object
additionalProperties: false
properties:
  preset:
    description: resolution preset to run
    enum: [smoke, default, paper]
    default: default
  presets:
    type: object
    propertyNames: {enum: [smoke, default, paper]}
    additionalProperties: {$ref: "#/$defs/preset"}
  solvers_to_run:
    description: "run only these solvers (e.g. --config 'solvers_to_run=[openfoam]'); the others show as not_run rows"
    type: array
    minItems: 1
    uniqueItems: true
    items: {enum: [openfoam, sph, cfd_dem, sph_dem]}
  archived_only:
    description: "build figures and tables from the runs already in results/runs (e.g. after `make restore`) and run no solver: a missing run is a not_run row naming the command that runs it"
    type: boolean
    default: false
  pept:
    description: "user PEPT (or tracer) results per case, overlaid in its figure: result.nc files written by `python -m analysis.pept`"
    type: object
    propertyNames: {pattern: "^[a-z0-9_]+$"}
    additionalProperties: {type: string, pattern: "^[A-Za-z0-9_./-]+[.]nc$"}
  smoke_cases:
    description: cases the CI smoke target runs (every solver of theirs that exists)
    type: array
    items: {type: string, pattern: "^[a-z0-9_]+$"}
  cases:
    type: object
    # case names become path components and job names: no shell or path characters
    propertyNames: {pattern: "^[a-z0-9_]+$", maxLength: 64}
    additionalProperties: {$ref: "#/$defs/case"}
  dem:
    description: DEM verification sweeps and packings per preset (a missing preset uses default)
    type: object
    propertyNames: {enum: [smoke, default, paper]}
    additionalProperties: {$ref: "#/$defs/dem_preset"}
  stability:
    description: "stability map points per preset (SPEC section 6, target `stability`): each point is a solver, a base case and one parameter set to a value; `settings` per solver are laid over the preset's regime settings of every point of that solver (tiny levels, short budgets)"
    type: object
    propertyNames: {enum: [smoke, default, paper]}
    additionalProperties: {$ref: "#/$defs/stability_preset"}
required: [presets, cases]

$defs:
  positive: {type: number, exclusiveMinimum: 0}
  dem_preset:
    type: object
    additionalProperties: false
    required: [contact, packings]
    properties:
      contact:
        type: object
        additionalProperties: false
        required: [codes, scenes, E, e, v]
        properties:
          codes: {type: array, minItems: 1, uniqueItems: true, items: {enum: [yade, lammps, openfoam]}}
          scenes: {type: array, minItems: 1, uniqueItems: true, items: {enum: [pair, wall]}}
          E: {description: "Young's modulus, Pa", type: array, minItems: 1,
              items: {type: number, minimum: 1.0e+3, maximum: 1.0e+11}}
          e: {description: "target restitution (0.02 to 1: the calibrated range)", type: array,
              minItems: 1, items: {type: number, minimum: 0.02, maximum: 1}}
          v: {description: "impact speed, m/s", type: array, minItems: 1,
              items: {type: number, exclusiveMinimum: 0, maximum: 20}}
          full_grid: {type: boolean, default: false}
          budget_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 600}
          oblique:
            description: oblique wall impacts, full grid; v_t/v_n must be in the sliding regime
            type: object
            additionalProperties: false
            properties:
              E: {type: array, items: {type: number, minimum: 1.0e+3, maximum: 1.0e+11}}
              e: {type: array, items: {type: number, minimum: 0.02, maximum: 1}}
              v_n: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 20}}
              vt_over_vn: {type: array, items: {type: number, minimum: 3.5, maximum: 100}}
      packings:
        type: object
        additionalProperties: false
        required: [C_s, L, seeds]
        properties:
          C_s: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0, maximum: 0.55}}
          L: {description: "section length, m", type: number, minimum: 0.008, maximum: 0.4}
          seeds: {type: array, minItems: 1, items: {type: integer, minimum: 0, maximum: 2147483647}}
          settle_s: {description: "settling time under gravity, s (0: none)", type: number,
                     minimum: 0, maximum: 10, default: 0}
  stability_preset:
    type: object
    additionalProperties: false
    required: [points]
    properties:
      settings:
        type: object
        propertyNames: {enum: [openfoam, sph, cfd_dem, sph_dem]}
        additionalProperties: {$ref: "#/$defs/regime_settings"}
      points:
        type: object
        # point names become path components and job names
        propertyNames: {pattern: "^[a-z0-9_]+$", maxLength: 64}
        additionalProperties: {$ref: "#/$defs/stability_point"}
  stability_point:
    type: object
    additionalProperties: false
    required: [solver, case, parameter, value]
    properties:
      solver: {enum: [openfoam, sph, cfd_dem, sph_dem]}
      case: {description: "base case (a name under cases)", type: string, pattern: "^[a-z0-9_]+$"}
      parameter:
        description: "what the point sets: dt_factor (sph, cfd_dem: the step over the bounds' step), hbp_m (sph: Papanastasiou m, s), E and e (cfd_dem: Young's modulus, Pa, and restitution), tau_y, n, K (fluid), U, Re (Newtonian: sets U), C_s, density_ratio (particle-laden: rho_s/rho)"
        enum: [dt_factor, hbp_m, E, e, tau_y, n, K, U, Re, C_s, density_ratio]
      value: {type: number}
      level: {description: "ladder level of the point's settings", type: string, pattern: "^L[0-9]+$", default: L0}
      expect: {description: "the verdict the point is meant to reach (the smoke subset's deliberately unstable points: unstable); tables flag a different one", enum: [ok, unstable, over_budget, failed]}
      settings: {$ref: "#/$defs/regime_settings"}
  ladder:
    description: resolutions from coarsest (L0) to finest
    type: array
    minItems: 1
    items: {type: integer, minimum: 2, maximum: 2000}
  regime:
    $ref: "#/$defs/regime_settings"
    required: [ladder, budget_s]
  regime_settings:
    type: object
    additionalProperties: false
    properties:
      ladder: {$ref: "#/$defs/ladder"}
      budget_s: {type: number, exclusiveMinimum: 0, maximum: 864000}
      max_iterations: {type: integer, minimum: 10, maximum: 10000000}
      axial_cells: {type: integer, minimum: 1, maximum: 10000}
      wedge_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 10}
      wall_grading: {description: "first/last radial cell size ratio (laminar, wall-integrated RAS models)", type: number, exclusiveMinimum: 0, maximum: 100}
      y_plus_kepsilon: {description: "first-cell y+ a k-epsilon mesh is sized for (log-law wall functions)", type: number, minimum: 11, maximum: 300}
      y_plus_resolved: {description: "largest first-cell y+ of a wall-integrated RAS mesh (every model but k-epsilon) at the coarsest level; halved with each doubling of the resolution", type: number, exclusiveMinimum: 0, maximum: 5}
      yield_regularisation: {description: "yield-stress viscosity: OpenFOAM's HerschelBulkley plateau, Papanastasiou's exponential (strainRateFunction table), or auto (plateau up to r_p = (1 - sheared_layer_share) R)", enum: [auto, plateau, papanastasiou]}
      sheared_layer_share: {description: "yield-stress flows: the sheared layer R - r_p gets cells no larger than (R - r_p) / (share N); uniform cells while r_p <= (1 - share) R", type: number, exclusiveMinimum: 0, maximum: 1}
      iteration_tolerance: {description: "extrapolated remaining change at which SIMPLE is converged", type: number, exclusiveMinimum: 0, maximum: 0.01}
      relax_U: {description: "SIMPLEC under-relaxation of U", type: number, exclusiveMinimum: 0, maximum: 1}
      relax_turbulence: {description: "under-relaxation of k, omega, epsilon", type: number, exclusiveMinimum: 0, maximum: 1}
      plug_creep_tolerance: {description: "allowed plug creep du/U of the regularised yield-stress plateau", type: number, exclusiveMinimum: 0, maximum: 0.5}
      max_plateau_span: {description: "largest gamma_w / plateau shear rate", type: number, minimum: 10, maximum: 1000000}
      axial_spacings: {description: "SPH periodic section length in particle spacings", type: integer, minimum: 4, maximum: 1000}
      steady_window: {description: "SPH steady-state window over the development time", type: number, exclusiveMinimum: 0, maximum: 10}
      steady_tolerance: {description: "SPH steady state: window-to-window change over U", type: number, exclusiveMinimum: 0, maximum: 0.5}
      gravity: {description: "SPH single phase: apply gravity across the pipe (c0 >= 10 sqrt(g D))", type: boolean}
      start_jitter: {description: "SPH start: standard deviation of the fluid particles' random displacement from the lattice, in dp (0: perfect lattice)", type: number, minimum: 0, maximum: 0.3}
      start_seed: {description: "SPH start: seed of the random displacement", type: integer, minimum: 0, maximum: 1000000}
      sample_se_target: {description: "SPH sampling: windows are sampled until the profile's standard error (RMS over the sections) is below this fraction of U", type: number, exclusiveMinimum: 0, maximum: 0.1}
      max_sample_windows: {description: "SPH sampling: most steady windows sampled", type: integer, minimum: 1, maximum: 100}
      wall_layout: {description: "SPH wall particles: cubic lattice (staircase) or rings at R + (j + 1/2) dp", enum: [cubic, rings]}
      scheme: {description: "SPH scheme: paper (WCSPH, Tait EOS + Fourtakas density diffusion, as Yang et al. 2024) , edac (entropically damped artificial compressibility with a transport velocity) or deltaplus (the paper's WCSPH with the delta+-SPH shifting velocity and its ALE terms)", enum: [paper, edac, deltaplus]}
      schemes: {description: "SPH: further schemes run beside `scheme`, each with settings laid over this regime's (e.g. a shorter ladder, fewer cases; its `cases` bind --configfile cases too, which otherwise run the regime's own scheme only); their runs are results/runs/{preset}/sph@{name}/..., their rows carry the scheme", type: object, propertyNames: {enum: [paper, edac, deltaplus]}, additionalProperties: {$ref: "#/$defs/regime_settings"}}
      integrator: {description: "SPH density/pressure update: half (half steps, the paper's) or predict (forces at the predicted field, trapezoidal update); default half for paper, predict for edac and deltaplus", enum: [half, predict]}
      edac_alpha: {description: "SPH edac: pressure diffusion nu_e = edac_alpha h c0 / 8", type: number, minimum: 0, maximum: 10}
      background: {description: "SPH edac: background pressure of the transport velocity over rho0 c0^2 (0: none)", type: number, minimum: 0, maximum: 10}
      bql: {description: "SPH edac: subtract the neighbours' average pressure in the pressure force (Basa, Quinlan & Lastiwka 2009)", type: boolean}
      sps_damping: {description: "SPH turbulent (SPS): the Smagorinsky length near the wall, none (C_s dp everywhere) or van_driest (C_s dp (1 - exp(-y+/26)), y+ from the correlation's friction velocity at the case's Re; lammps README, SPS)", enum: [none, van_driest]}
      sps_length: {description: "SPH turbulent (SPS): the length of nu_SPS = l^2 |S|, smagorinsky (C_s dp, the paper's LES closure) or nikuradse (the pipe mixing length R (0.14 - 0.08 (r/R)^2 - 0.06 (r/R)^4), a RANS closure with no isotropic part); sps_damping applies to either (lammps README, SPS)", enum: [smagorinsky, nikuradse]}
      sps_form: {description: "SPH turbulent (SPS): how nu_SPS enters momentum, stress (the SPS stress tensor of the paper's eq. 17-18) or viscosity (rho nu_SPS added to each particle's viscosity in the laminar term's pair form, as HBP's; no isotropic part; lammps README, SPS)", enum: [stress, viscosity]}
      wall_function: {description: "SPH turbulent (SPS), Newtonian: none, or spalding (each fluid particle's viscosity in its pairs with wall particles is mu y+/u+ from Spalding's law at its distance and speed, kappa 0.41, B 5.2; lammps README, SPS) or spalding_layer (the same on the first layer only, fluid within one spacing of the wall) or spalding_sampled (Schumann's wall model: one wall stress from Spalding's law at the mean speed and distance of the fluid within wall_sample_dp of the wall, carried by every wall pair)", enum: [none, spalding, spalding_layer, spalding_sampled]}
      wall_sample_dp: {description: "SPH, wall_function spalding_sampled: the band [Y1, Y2] from the wall, in particle spacings, whose mean speed and distance give the wall stress; default [1.0, 2.0]", type: array, items: {type: number, minimum: 0, maximum: 10}, minItems: 2, maxItems: 2}
      shift_factor: {description: "SPH deltaplus: shifting velocity over Sun et al. 2019's 2h u_max sum [1 + 0.2 (W/W(dp))^4] grad W V", type: number, exclusiveMinimum: 0, maximum: 10}
      shift_cap: {description: "SPH deltaplus: largest shifting velocity over u_max", type: number, exclusiveMinimum: 0, maximum: 1}
      mean_density: {description: "SPH deltaplus: zero removes the fluid's mean density rate each step (a closed periodic pipe's mean density is its mass over its volume; the shift otherwise drifts it), free keeps it", enum: [zero, free]}
      shift_ale: {description: "SPH deltaplus: ALE terms of the shift in continuity and momentum: gradient (du.grad rho, (du.grad) v), conservative (Antuono et al. 2021's divergence forms) or none (plain shifting)", enum: [gradient, conservative, none]}
      section_length_R: {description: "CFD-DEM periodic section length in pipe radii", type: number, minimum: 0.5, maximum: 100}
      axial_cell_dp: {description: "CFD-DEM axial cell length in particle diameters", type: number, minimum: 0.5, maximum: 20}
      dt: {description: "CFD-DEM fluid time step, s (DPMFoam subcycles the collisions within it)", type: number, exclusiveMinimum: 0, maximum: 0.01}
      chunk_s: {description: "CFD-DEM controller: simulated time per restart chunk, s", type: number, exclusiveMinimum: 0, maximum: 100}
      max_chunks: {description: "CFD-DEM controller: most chunks before sampling starts", type: integer, minimum: 1, maximum: 1000}
      flux_tolerance: {description: "CFD-DEM controller: allowed |U_measured/U - 1| at steady state", type: number, exclusiveMinimum: 0, maximum: 0.5}
      window_s: {description: "CFD-DEM sampling window, s of simulated time", type: number, exclusiveMinimum: 0, maximum: 1000}
      settle_rate: {description: "CFD-DEM and SPH-DEM developed test (default 0.07): largest trend of the mean particle height, radii per second", type: number, exclusiveMinimum: 0, maximum: 10}
      settle_window_s: {description: "CFD-DEM and SPH-DEM developed test (default 0.9): simulated time the particle-height trend is fitted over, s", type: number, exclusiveMinimum: 0, maximum: 1000}
      sample_every: {description: "CFD-DEM sampling: fluid steps between parcel samples", type: integer, minimum: 1, maximum: 100000}
      max_overlap_dp: {description: "CFD-DEM check: largest allowed particle overlap, fraction of d_p", type: number, exclusiveMinimum: 0, maximum: 0.5}
      dt_factor: {description: "time-stepped solvers (sph, cfd_dem, sph_dem): the step as a multiple of the one the bounds give (sph: the tightest of the acoustic, viscous and body-force bounds; cfd_dem: the fluid step `dt`; sph_dem: also the drag and contact bounds); 1 by default, the stability map runs 0.5-2 and beyond", type: number, exclusiveMinimum: 0, maximum: 100}
      contact_E: {description: "CFD-DEM: particles' Young's modulus, Pa (default: the paper's Table 2)", type: number, minimum: 1.0e+3, maximum: 1.0e+11}
      contact_e: {description: "CFD-DEM: restitution coefficient (default: the paper's Table 2)", type: number, minimum: 0.02, maximum: 1}
      papanastasiou_m: {description: "SPH yield-stress fluids: m of the paper's eq. 16, s (default the paper's 10)", type: number, exclusiveMinimum: 0, maximum: 1.0e+6}
      packing_seed: {description: "CFD-DEM and SPH-DEM: seed of the YADE packing used as initial positions", type: integer, minimum: 0, maximum: 1000000}
      coupling_hc_dp: {description: "SPH-DEM: smoothing length of the porosity and coupling kernel over d_p (support 2 hc)", type: number, minimum: 0.5, maximum: 4}
      self_correction: {description: "SPH-DEM: what the drag takes out of the kernel-averaged fluid velocity: suspension (default) the mean disturbance of the sphere and of its neighbours at the local solid fraction, own the sphere's own disturbance only (lammps README, SPH-DEM)", enum: [suspension, own]}
      hold_volume: {description: "SPH-DEM, paper scheme: fix sph/wendland/integrate hold_volume D, the fluid's mean true density (its mass over sum m eps / rho) held at rho0 (1 + D) after each step, a background pressure of about rho0 c0^2 D, since in the closed section nothing restores the continuity's drift of it; false leaves it free (default 5e-4; lammps README, SPH-DEM pipe adapter)", oneOf: [{type: boolean, enum: [false]}, {type: number, minimum: 0, maximum: 0.01}]}
      wall_correction: {description: "SPH-DEM: the porosity kernel at the pipe wall: renormalise divides each fluid particle's solid sum by the part of its kernel inside the pipe, mirror (default) adds each sphere near the wall again beyond it, none leaves the cut kernel (lammps README, SPH-DEM pipe adapter)", enum: [none, renormalise, mirror]}
      contact_steps: {description: "SPH-DEM: time steps per Hertz contact time (DPMFoam's collision resolution is 12)", type: number, minimum: 5, maximum: 200}
      max_steps: {description: "sph, sph_dem: most time steps of a run; one that reaches them ends over_budget with its last window, like one at the wall budget (the time steps do not depend on the machine, so two runs of the same steps can be compared)", type: integer, minimum: 1, maximum: 1000000000}
      ranks: {description: "sph, sph_dem: MPI ranks of each run (mpiexec of the venv's MPICH, one thread per rank; the rule books them on one node); 1 runs serial. OpenFOAM takes the case field openfoam_ranks, CFD-DEM runs serial", type: integer, minimum: 1, maximum: 256}
      coefh: {description: "sph: smoothing length h = coefh sqrt(3) dp (kernel support 2h), default 1 (the paper's DualSPHysics value); the time-step bounds follow h (lammps README, Smoothing length)", type: number, minimum: 0.6, maximum: 1.5}
      threads: {description: "sph: OpenMP threads per MPI rank in the SPH pair passes (pair_style sph/wendland threads; the rule books ranks x threads cores); 1 runs the serial passes", type: integer, minimum: 1, maximum: 64}
      cases: {description: "run this solver for these built-in cases only (default: every case of the regime that lists it; cases from a --configfile always run)", type: array, minItems: 1, uniqueItems: true, items: {type: string, pattern: "^[a-z0-9_]+$"}}
  preset:
    type: object
    description: per solver, per regime (laminar | turbulent | particle_laden) ladders and budgets
    propertyNames: {enum: [openfoam, sph, cfd_dem, sph_dem]}
    additionalProperties:
      type: object
      propertyNames: {enum: [laminar, turbulent, particle_laden]}
      additionalProperties: {$ref: "#/$defs/regime"}
    # regime setting ranks is the LAMMPS solvers' (OpenFOAM: the case field openfoam_ranks);
    # inside allOf, so that additionalProperties above still checks every solver's regimes
    allOf:
      - properties:
          openfoam: {additionalProperties: {properties: {ranks: {const: 1}, threads: {const: 1}, coefh: {const: 1}}}}
          cfd_dem: {additionalProperties: {properties: {ranks: {const: 1}, threads: {const: 1}, coefh: {const: 1}}}}
          sph_dem: {additionalProperties: {properties: {threads: {const: 1}, coefh: {const: 1}}}}
  fluid:
    type: object
    additionalProperties: false
    required: [rho]
    properties:
      rho: {description: "density, kg/m3", type: number, exclusiveMinimum: 0, maximum: 25000}
      mu: {description: "dynamic viscosity, Pa s", type: number, exclusiveMinimum: 0, maximum: 1000}
      K: {description: "consistency, Pa s^n", type: number, exclusiveMinimum: 0, maximum: 1000}
      n: {description: "flow index", type: number, exclusiveMinimum: 0, maximum: 3}
      tau_y: {description: "yield stress, Pa", type: number, minimum: 0, maximum: 10000}
  particles:
    type: object
    additionalProperties: false
    required: [d_p, rho_s, C_s]
    properties:
      d_p: {description: "particle diameter, m", type: number, exclusiveMinimum: 0, maximum: 0.02}
      rho_s: {description: "particle density, kg/m3", type: number, exclusiveMinimum: 0, maximum: 25000}
      C_s: {description: "mean solids volume fraction", type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.64}
  case:
    type: object
    additionalProperties: false
    required: [family, fluid, U, solvers]
    properties:
      family:
        enum: [laminar_newtonian, laminar_power_law, laminar_bingham, laminar_hb,
               turbulent_newtonian, particle_laden_laminar, particle_laden_turbulent]
      figure:
        description: paper figure the case belongs to; cases without one appear only in `custom`
        enum: [fig06, fig07, fig08, fig09, fig10, fig11, fig12, fig13]
      description: {type: string}
      fluid: {$ref: "#/$defs/fluid"}
      particles: {$ref: "#/$defs/particles"}
      U: {description: "bulk velocity, m/s", type: number, exclusiveMinimum: 0, maximum: 20}
      mesh:
        description: OpenFOAM mesh of a single-phase case (axisymmetric wedge, or the 3D O-grid)
        enum: [wedge, ogrid]
      openfoam_ranks:
        description: MPI ranks of the case's OpenFOAM runs (single phase; decomposePar with scotch, mpirun, reconstructPar); 1 runs serial
        type: integer
        minimum: 1
        maximum: 256
      turbulence_model:
        description: RAS model of a turbulent case; default Lien-Leschziner low-Re k-epsilon below Re 10000 (the paper has k-omega SST there; see the OpenFOAM README), k-epsilon above (as the paper)
        enum: [LienLeschziner, kOmegaSST, kEpsilon, kOmega, LaunderSharmaKE, SpalartAllmaras, LamBremhorstKE]
      solvers:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [openfoam, sph, cfd_dem, sph_dem]}
    allOf:
      - if: {properties: {family: {enum: [laminar_newtonian, turbulent_newtonian, particle_laden_turbulent]}}}
        then: {properties: {fluid: {required: [rho, mu], not: {anyOf: [{required: [K]}, {required: [n]}, {required: [tau_y]}]}}}}
      - if: {properties: {family: {enum: [laminar_power_law, particle_laden_laminar]}}}
        then: {properties: {fluid: {required: [rho, K, n], not: {anyOf: [{required: [mu]}, {required: [tau_y]}]}}}}
      - if: {properties: {family: {const: laminar_bingham}}}
        then: {properties: {fluid: {required: [rho, K, tau_y], properties: {n: {const: 1}}, not: {required: [mu]}}}}
      - if: {properties: {family: {const: laminar_hb}}}
        then: {properties: {fluid: {required: [rho, K, n, tau_y], not: {required: [mu]}}}}
      - if: {properties: {family: {enum: [turbulent_newtonian, particle_laden_turbulent]}}}
        else: {not: {required: [turbulence_model]}}
      - if: {properties: {family: {enum: [particle_laden_laminar, particle_laden_turbulent]}}}
        then: {required: [particles], not: {required: [mesh]}, properties: {openfoam_ranks: {const: 1}}}
        else: {not: {required: [particles]}}
