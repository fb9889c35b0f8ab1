# Paper-scale configuration: the whole study at the density of Li et al. (2010).
# Units: mm, ms, kg, kN, GPa. Every key is described in src/ribwork/schemas/.
name: default
description: Paper-scale run of the whole study (mesh density of the paper, all rib levels).

surfaces:                  # parametric 50th-percentile-male ribcage (data/geometry), mm
  source: parametric       # or 'folder' with folder: <your surfaces>
  folder: ""
  triangle_size: 1.5       # target triangle edge, mm (ring spacing along each part; vertebrae >= 2)
  # Facets within 0.01 mm of the parametric sections (like a CAD system's STL chord height), so
  # the mesh is measured against the model's shape rather than against 2-mm facets.
  chord_tolerance: 0.01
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

meshing:                   # multi-block hex mesh, mm
  rib:
    element_length: 2.5    # rib element edges of 2-3 mm (Li et al. 2010b)
    n_around: 16           # each rib: the fewest nodes around, 16 to sweep.n_around_max, that meet
    n_through: 1           # the quality and fidelity limits (18 on rib 1; with hutchinson, on ribs 1, 7 and 8)
    potting_length: 20.0
    ring_fraction: 0.3
    inner_bulge: 0.85
    max_core_aspect: 3.5
  cartilage:
    n_around: 16           # each cartilage likewise, 16 to sweep.n_around_max (20 on 2, 3, 5; 18 on 1, 4, 6-10)
    max_core_aspect: 5.0   # one row of central cells on cartilages 1 and 5-12
    max_sag_along: 0.03    # closer stations where the cartilages bend
    element_length: 3.0    # cartilages 1-12 keep every quality limit; ~2,400 fewer hexahedra
  sweep:
    n_around_max: 20
    symmetry_tolerance: 0.5
    axis_spacing: 1.0      # 1 mm slicing planes, as in the paper
    curvature_weight: 0.9
    sag_iterations: 4
    surface_fit_iterations: 2
    max_station_aspect: 3.8
  intercostal:
    element_size: 3.0      # the paper's 3-mm quad-dominant layer
    max_gap: 40.0
  vertebrae:
    voxel_size: 4.0
  checks:
    quality: true
    fidelity: true
    # Fidelity enforced on every part swept from a surface; the vertebrae are rigid voxel meshes.
    fidelity_parts: [rib, cartilage, sternum]
    # Quality limits enforced on every part family with elements of its own (vertebrae are rigid);
    # rib 1's cartilage descends onto the manubrium and blends from its flat rib end over its
    # whole length (data/geometry/rib_levels.csv), so all 12 cartilages meet them.
    parts: [rib, cartilage, sternum, intercostal, disc]

thickness:
  atlas: null              # null: the stand-in atlas calibrated to Table 1; else a measured atlas CSV
  s_outside: clamp
  axis:                    # swept-cylinder centroidal axis (Li et al. 2010, Figure 2), mm
    interval: 1.0          # 1 mm, as in the paper
    cylinder_radius: 15.0
    cylinder_length: 8.0   # at least twice the longitudinal element length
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
    end_time: 0.1          # ms of simulated time (about 560 cycles)
    sternal_force: 0.1     # kN
  rib_segment:             # Kindig 2009 rib-segment A-P bending, dynamic and quasi-static
    # ribs 2 and 3 (their stiffness ratio is a target) and 4 (the calibration level) keep the default run within
    # its hour on two cores; workflow/config/rib_segment_all_levels.yaml adds levels 5-10
    levels: [2, 3, 4]
    rates: [dynamic, quasi_static]
    calibration_points: 2  # the two ends of the cortical-E range
    mesh_convergence:      # ribs 4 and 8 rerun on the quick configuration's mesh (5-mm elements, 8 nodes around)
      levels: [4, 8]
      mesh_config: workflow/config/quick.yaml
  rib_ring:                # Kindig 2010 rib ring pushed at the sternum, 22 mm (time scaled, Cowper-Symonds C x the scale)
    # At this time scale the run is NOT quasi-static, and the study's ratios are not to be compared with the
    # paper's: the ring (about 0.75 N/mm at the loader, carrying ribs, cartilages and sternal section) has a
    # fundamental period of the order of the test's 110 ms, so an 11-ms run is a fraction of one period and the
    # sternal section leaves the plate and is caught again. Measured on the default mesh of the earlier
    # geometry (surfaces.rib_shape: hutchinson; 13,698 elements, one thread): baseline 22.7 N final (mean over the last mm), peak 151 N, kinetic energy up to 2.3 x the internal
    # energy, 147 s CPU; the half-rate check (time scale 5) 11.8 N, -48 %; sternum x100 0 N (the section off the
    # plate at the end) (all with the cartilage on IHQ 4). On the quick mesh at time scale 1 (no scaling) the curve
    # is smooth: 15.7 N at 22 mm with the cartilage on IHQ 6, kinetic under 5 % of internal from ~60 ms on, 951 s
    # CPU (workflow/config/rib_ring_test_speed.yaml gives the measurements). The default keeps the time-scaled runs (the
    # baseline, the cartilage modulus x100 and x0.01, the half-rate check: ~12 min CPU) so that the study's
    # machinery and its quasi-static checks run in the main job, and says in the chapter that they fail;
    # workflow/config/rib_ring_test_speed.yaml runs at the test's speed (32 min CPU per default-mesh run: a cluster's job),
    # workflow/config/rib_ring_paper_study.yaml adds the paper's other four runs.
    levels: [3]            # the paper's ring 3
    study_level: 3
    time_scale: 10.0
    parameters: [cartilage_modulus]
    factors: [100.0, 0.01]
    morris:                # the global (Morris) study: 6 runs per trajectory (5 factors), so 10 trajectories are 60 runs: a
      enabled: false       # cluster's job (workflow/config/rib_ring_global_study.yaml, with rib_ring_test_speed.yaml
      trajectories: 10     # for quasi-static runs); the chapter says it was not run

solver:
  verification_quick: false   # coarse verification meshes (quick) or converged ones

report:
  render_width: 1600
