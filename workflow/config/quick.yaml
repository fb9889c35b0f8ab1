# Quick configuration: a coarse version of the whole study for tests and a first look.
# Values not given here take the schema defaults (src/ribwork/schemas/).
name: quick
description: Coarse run of the whole workflow in a few minutes, for tests and a first look.

surfaces:                  # parametric 50th-percentile-male ribcage (data/geometry), mm
  source: parametric       # or 'folder' with folder: <your surfaces>
  folder: ""
  triangle_size: 4.0       # target triangle edge, mm
  rib_shape: holcombe2016  # CT-based rib shape model; or hutchinson (the earlier shape, for comparison)
  rib_scale: 1.0           # factor on the ribs' size (Hutchinson's S, C, h or Holcombe's Sx)

experiments:
  # Offline mirror of the external curve files, relative to the repository root (the project's
  # machines have no internet); null downloads from the pinned public URLs instead.
  mirror: ../shared/reference/experiments
  user_curves: null
  corridor:
    methods: [lessley, arclength]
    n_points: 100
    k_sd: 1.0            # +-1 SD ellipses, as in Lessley et al. (2004) and the paper
    monotone_tolerance: 0.5

meshing:                   # coarse multi-block hex mesh for tests, mm
  rib:
    element_length: 5.0
    n_around: 16           # as default: 12 around smooths rib 1 (Table 1 shifts > 2 %)
    n_through: 1
    potting_length: 20.0
  cartilage:
    n_around: 8
  intercostal:
    element_size: 6.0
    max_gap: 40.0
  vertebrae:
    voxel_size: 6.0
  sweep:
    symmetry_tolerance: 0.5
    axis_spacing: 2.0
    curvature_weight: 0.9   # as default (Table 1 within 2 % of the default mesh's)
    # Stations 5 mm apart everywhere: the default's cap (3.8) would crowd the coarse mesh's stations
    # at the thin rib ends, and the nodal (unweighted) Table 1 statistics would follow them (+2-6 %).
    max_station_aspect: 8.0
  checks:
    quality: false          # coarse mesh for tests: measured only
    fidelity: false

thickness:
  atlas: null              # null: the stand-in atlas calibrated to Table 1; else a measured atlas CSV
  s_outside: clamp
  axis:                    # swept-cylinder centroidal axis (Li et al. 2010, Figure 2), mm
    interval: 1.0          # 1 mm, as in the paper
    cylinder_radius: 15.0
    cylinder_length: 12.0  # coarse mesh: longer elements, longer cylinder
    tolerance: 0.01
    max_iterations: 30
    principal_axis_smoothing: 10.0
  atlas_grid:
    n_s: 41
    n_t: 36

models:                    # whole-ribcage deck from mesh, thickness and data/materials (mm, ms, kg, kN, GPa)
  mass_scaling_dt: 2.0e-4  # ms; DT2MS = -value
  hourglass_ihq: 4
  shell_nip: 3
  costovertebral_lambda: 1.0
  smoke:
    end_time: 0.04         # ms of simulated time (about 220 cycles)
    output_interval: 0.002 # ms between energy samples
    sternal_force: 0.1     # kN
  rib_segment:             # Kindig 2009 rib-segment A-P bending
    levels: [4, 2]
    rates: [quasi_static]
    end_time: 0.3          # ms: a short check of deck, run and rating (a few hundred cycles), not a validation
    scaling_check_displacement: 0.02  # mm: the halved-scaling rerun's code path, not the evidence
    calibration_rate: quasi_static    # the calibration protocol's code path on the quick runs
    calibration_points: 2
    mesh_convergence:      # this is the coarse mesh the default configuration's study compares with
      levels: []
  rib_ring:                # Kindig 2010 rib ring: a check of deck, run and study, not a validation
    levels: [3]
    study_level: 3
    # the first 8 of the test's 22 mm, at the test's speed (8 mm in 40 ms), time scaled: 2 ms and 4,445 cycles a
    # run (22 mm: 5.5 ms, 12,223 cycles), 16-25 s CPU each on a loaded machine; every run is far from
    # quasi-static (kinetic energy 4-42 x the internal) and its force is the ring's inertia, as the runs say
    displacement: 8.0
    test_time: 40.0
    time_scale: 20.0       # time scale 40 halves a run but failed the baseline's energy balance (10 %; earlier geometry)
    parameters: [cartilage_modulus]
    factors: [0.01]
    morris:                # the global study's wiring on the quick mesh: 2 trajectories over 2 factors = 6 runs
      enabled: true
      trajectories: 2
      factors: [cartilage_modulus, joint_stiffness_scale]

solver:
  verification_quick: true   # coarse verification meshes (quick) or converged ones

report:
  render_width: 900
