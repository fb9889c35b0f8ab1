type: object
description: >
  Configuration of the model-building stage: how the mesh, the cortical thickness cards and the
  materials (data/materials) become the whole-ribcage deck results/models/ribcage/ribcage.k, and the
  smoke run that checks it. Defaults are those of ribwork.models.settings (a test checks they agree).
  Units: mm, ms, kg, kN, GPa.
additionalProperties: false
default: {}
properties:
  tssfac:
    type: number
    default: 0.9
    description: Time step scale factor (*CONTROL_TIMESTEP TSSFAC), in (0, 1].
  mass_scaling_dt:
    type: number
    default: 2.0e-4
    description: >
      ms; every element whose critical time step is below it gets mass so that its step equals it
      (*CONTROL_TIMESTEP DT2MS = -value). 0 switches mass scaling off.
  hourglass_ihq:
    type: integer
    default: 4
    description: "*HOURGLASS IHQ of every deformable part: 1-3 viscous, 4-5 Flanagan-Belytschko stiffness."
  hourglass_qm:
    type: number
    default: 0.05
    description: "*HOURGLASS QM (hourglass coefficient)."
  cartilage_hourglass_ihq:
    type: integer
    default: 6
    description: "*HOURGLASS IHQ of the costal cartilage hexahedra (their own card; the cartilage surface shells keep
      the deformable parts' card): 6 Belytschko-Bindeman assumed strain (bends correctly with QM 1), 1-5 as
      hourglass_ihq."
  cartilage_hourglass_qm:
    type: number
    default: 1.0
    description: "*HOURGLASS QM of the costal cartilage hexahedra (1 with IHQ 6)."
  shell_nip:
    type: integer
    default: 3
    description: Through-thickness integration points of every shell section (*SECTION_SHELL NIP), 1-10.
  sternum_cortical_thickness:
    type: number
    default: 1.0
    description: mm, thickness of the sternum's cortical shells (the thickness map covers the ribs only).
  intercostal_thickness:
    type: number
    default: 3.0
    description: mm, thickness of the intercostal muscle shells (the paper's 3-mm layer).
  disc_thickness:
    type: number
    default: 1.0
    description: mm, thickness of the intervertebral disc perimeter shells.
  surface_shell_thickness:
    type: number
    default: 0.5
    description: >
      mm, thickness of the surface shells of parts the mesh also fills with solids (the costal
      cartilages); they become a part of their own with the same material.
  costovertebral_lambda:
    type: number
    default: 1.0
    description: The paper's lambda, a factor on the costovertebral moment-rotation curves (1 = the data's).
  intervertebral_lambda:
    type: number
    default: 1.0
    description: A factor on the intervertebral moment-rotation curves (1 = the data's).
  tie_distance:
    type: number
    default: 2.0
    description: >
      mm; the nodes of a costal cartilage's end that lie within it of the face they meet (the rib's
      sternal end face, the sternum's attachment face) and project inside it are tied there, the gap
      closed. A larger value closes larger gaps and can invert the cartilage's end elements.
  smoke:
    type: object
    description: The smoke run of the whole ribcage (vertebrae held, a small sternal load ramped over the run).
    additionalProperties: false
    default: {}
    properties:
      end_time:
        type: number
        default: 0.1
        description: ms of simulated time.
      sternal_force:
        type: number
        default: 0.1
        description: kN, total load toward posterior, spread evenly over the sternum's nodes, ramped from 0.
      output_interval:
        type: number
        default: 0.005
        description: ms between energy samples.
      energy_tolerance:
        type: number
        default: 0.01
        description: Largest energy balance error accepted, as a fraction of the largest total energy.
  rib_segment:
    type: object
    description: >
      The isolated-rib A-P bending test of Kindig (2009), the paper's Figure 3: one deck and one dynamic run
      per rib level (ribwork.models.rib_segment, ribwork.models.rib_segment_run).
    additionalProperties: false
    default: {}
    properties:
      side:
        type: string
        default: L
        description: Which rib of each level is tested (L or R; the mesh is symmetric).
      velocity:
        type: number
        default: 1.0
        description: mm/ms (= m/s), the anterior bracket's speed along d after the ramp (dynamic rate).
      quasi_static_velocity:
        type: number
        default: 0.5
        description: >
          mm/ms, the bracket's speed in the time-scaled quasi-static run; the Cowper-Symonds C is multiplied by
          quasi_static_velocity / quasi_static_test_velocity so that the rate effect is the test's. The faster of
          the two speeds tried (1 and 0.5 mm/ms) whose run passes the scaling check on the default mesh
          (docs/rib-segment-scaling.md: 1 mm/ms misses it where the rib yields).
      quasi_static_test_velocity:
        type: number
        default: 0.002
        description: mm/ms (= 2 mm/s), the quasi-static test's speed.
      quasi_static_ramp_time:
        type: number
        default: 10.0
        description: >
          ms over which the quasi-static run's bracket speed rises from 0 along a half cosine (longer than the
          rib's lowest period, so the rib is hardly set vibrating).
      rates:
        type: array
        items:
          type: string
          enum: [dynamic, quasi_static]
        default: [dynamic, quasi_static]
        description: The loading rates the workflow runs at every level.
      scaling_check_level:
        type: integer
        default: 2
        description: >
          Rib level rerun quasi-statically with the time and mass scaling halved (the evidence that the
          scaled run is quasi-static); 0 for none.
      scaling_check_displacement:
        type: number
        default: 15.0
        description: mm of end-to-end displacement over which the halved-scaling run is compared.
      calibration_level:
        type: integer
        default: 4
        description: >
          The one rib level on which the calibration protocol may tune rib cortical E inside the range of
          data/materials/calibration_ranges.csv (objective: its ISO/TS 18571 score); 0 for none (every level
          blind).
      calibration_rate:
        type: string
        enum: [dynamic, quasi_static]
        default: dynamic
        description: The rate of the calibration runs (one of rates).
      calibration_points:
        type: integer
        default: 3
        description: Runs evenly spaced over the calibration range, both ends included.
      ramp_time:
        type: number
        default: 2.0
        description: ms over which the dynamic run's bracket speed rises from 0 along a half cosine.
      displacement_margin:
        type: number
        default: 0.15
        description: The run lasts until D reaches the corridor's end displacement x (1 + margin).
      max_displacement:
        type: number
        default: 60.0
        description: mm of end-to-end displacement run on a level without a corridor.
      end_time:
        type: number
        default: 0.0
        description: ms; when > 0 every run stops there (short checks, the quick configuration); 0 runs in full.
      bracket_size:
        type: number
        default: 10.0
        description: mm, edge of each bracket's rigid cube.
      pin_half_length:
        type: number
        default: 5.0
        description: mm, half the distance between the two node pairs of each revolute joint.
      end_fraction:
        type: number
        default: 0.02
        description: The cortical nodes within this fraction of s of each rib end give the pin's position.
      path_stations:
        type: integer
        default: 40
        description: Stations along s of the rib's centroidal path (the major plane's fit).
      tssfac:
        type: number
        default: 0.9
        description: Time step scale factor of the rib-segment runs, in (0, 1].
      mass_scaling_dt:
        type: number
        default: 5.0e-4
        description: ms, DT2MS = -value of the rib-segment runs (0 = none); the added mass is reported per run.
      output_interval:
        type: number
        default: 0.05
        description: ms between force, energy and rigid-body samples.
      cfc:
        type: number
        default: 60.0
        description: SAE J211 channel frequency class (Hz) of the force filter.
      energy_tolerance:
        type: number
        default: 0.05
        description: Largest |energy balance error| (fraction of the external work) of a run that passes.
      levels:
        type: array
        items:
          type: integer
        default: [2, 3, 4, 5, 6, 7, 8, 9, 10]
        description: Rib levels the workflow runs at the dynamic rate (the first one's set-up is pictured).
      mesh_convergence:
        type: object
        description: >
          Mesh convergence of the rib segment (ribwork.models.rib_segment_convergence): the levels rerun on the
          mesh that another configuration's meshing and thickness sections build from this workflow's surfaces
          and thickness atlas, their force at one end-to-end displacement compared with this mesh's.
        additionalProperties: false
        default: {}
        properties:
          levels:
            type: array
            items: {type: integer}
            default: [4, 8]
            description: Rib levels compared (1-12); an empty list runs no comparison.
          rate:
            type: string
            enum: [dynamic, quasi_static]
            default: dynamic
            description: Rate of the compared runs (the dynamic one reaches the displacement soonest).
          displacement:
            type: number
            default: 20.0
            description: mm of end-to-end displacement at which the two meshes' forces are compared.
          tolerance:
            type: number
            default: 0.05
            description: Largest |force difference| there, as a fraction of this mesh's force.
          mesh_config:
            type: string
            default: workflow/config/quick.yaml
            description: >
              Configuration file (relative to the repository) whose meshing and thickness sections build the
              other mesh; the surfaces and the thickness atlas stay this workflow's.
  rib_ring:
    type: object
    description: >
      The rib-ring test of Kindig (2010), the paper's Figure 4: both ribs of a level, their cartilages and a
      cut sternal section, the vertebra fixed, an L-shaped rigid loader pushing the section posteriorly
      (ribwork.models.rib_ring, rib_ring_run, rib_ring_report), and the paper's one-at-a-time sensitivity
      study on one level (Figures 7 and 8). The quasi-static test is time and mass scaled; the
      Cowper-Symonds C is multiplied by time_scale so the rate effect stays the test's.
    additionalProperties: false
    default: {}
    properties:
      displacement:
        type: number
        default: 22.0
        description: mm of loader travel (the paper's final displacement).
      test_time:
        type: number
        default: 110.0
        description: ms at which the paper's loader reaches that displacement.
      time_scale:
        type: number
        default: 20.0
        description: >
          The run reaches the displacement this many times sooner than the test (time scaling); the
          Cowper-Symonds C of every plastic material is multiplied by it.
      ramp_fraction:
        type: number
        default: 0.2
        description: The loader's speed rises as a half cosine over this fraction of the run, in (0, 1).
      sternal_cut:
        type: number
        default: 0.5
        description: >
          The sternum is cut this fraction of the way from the level's cartilage attachments to the
          neighbouring levels' (the paper's halfway: 0.5), in (0, 1].
      loader_gap:
        type: number
        default: 0.2
        description: mm between each plate and the sternal section at the start.
      plate_margin:
        type: number
        default: 10.0
        description: mm the loader's plates reach beyond the sternal section (the bottom plate also beyond the travel).
      plate_element_size:
        type: number
        default: 4.0
        description: mm, edge of the loader's rigid shells.
      contact_sfs:
        type: number
        default: 1.0
        description: Penalty scale SFS of the loader contact (frictionless, FS = 0).
      tssfac:
        type: number
        default: 0.9
        description: "*CONTROL_TIMESTEP TSSFAC of the ring runs, in (0, 1]."
      mass_scaling_dt:
        type: number
        default: 5.0e-4
        description: ms; elements below it get mass (DT2MS = -value); 0 = none.
      output_interval:
        type: number
        default: 0.05
        description: ms between force, energy and rigid-body samples.
      final_window:
        type: number
        default: 1.0
        description: >
          mm; the final force is the mean resultant loader force over the last this much of the travel
          (the penalty contact's force chatters from sample to sample).
      snapshots:
        type: integer
        default: 20
        description: Deformed-shape states over the run; the pictures take those nearest 0, half and all of the travel.
      energy_tolerance:
        type: number
        default: 0.05
        description: Largest |energy balance error| (fraction of the external work) of a passed run.
      kinetic_limit:
        type: number
        default: 0.05
        description: Kinetic / internal energy under which a run must fall, and stay, before the final force's window to count as quasi-static.
      rate_tolerance:
        type: number
        default: 0.03
        description: Largest |change of the final force| when the time scale is halved (the quasi-static check).
      study_level:
        type: integer
        default: 3
        description: Rib level of the paper's one-at-a-time study (the paper's ring 3).
      levels:
        type: array
        items: {type: integer}
        default: [3]
        description: Rib levels whose baseline ring the workflow runs (1-10, levels with cartilage on the sternum).
      parameters:
        type: array
        items: {type: string, enum: [cartilage_modulus, joint_stiffness_scale, sternum_modulus]}
        default: [cartilage_modulus, joint_stiffness_scale, sternum_modulus]
        description: Parameters of the one-at-a-time study (each multiplied by every factor, the others at baseline).
      factors:
        type: array
        items: {type: number}
        default: [100.0, 0.01]
        description: Factors of the one-at-a-time study (each > 0).
      rate_check:
        type: boolean
        default: true
        description: Also run the study level's baseline at half the time scale (the quasi-static check).
      end_time:
        type: number
        default: 0.0
        description: ms; > 0 stops every ring run there (short checks), 0 runs the whole travel.
      morris:
        type: object
        description: >
          The global sensitivity study on the study level (ribwork.models.rib_ring_morris): Morris elementary
          effects of the final loader force over the parameters in factors (up to five), sampled and analysed
          with SALib; every sample is a rib-ring case morris_NNN, trajectories x (k + 1) runs in all.
        additionalProperties: false
        default: {}
        properties:
          enabled:
            type: boolean
            default: false
            description: Run the study (its runs cost trajectories x (k + 1) ring runs; the chapter says when it was not run).
          trajectories:
            type: integer
            default: 10
            description: r, the number of Morris trajectories (each k + 1 runs), at least 2.
          factors:
            type: array
            items:
              type: string
              enum: [cartilage_modulus, joint_stiffness_scale, sternum_modulus, cortical_modulus, cortical_thickness_scale]
            default: [cartilage_modulus, joint_stiffness_scale, sternum_modulus, cortical_modulus, cortical_thickness_scale]
            description: The k parameters the study varies (at least two); the others stay at the baseline deck's values.
          grid_levels:
            type: integer
            default: 4
            description: p, levels of the Morris grid over each parameter's range (SALib's num_levels), even.
          seed:
            type: integer
            default: 20100101
            description: Seed of SALib's sampler and of the bootstrap of the mu* confidence interval.
          num_resamples:
            type: integer
            default: 1000
            description: Bootstrap resamples of the mu* confidence interval.
          confidence_level:
            type: number
            default: 0.95
            description: Level of the mu* confidence interval, in (0, 1).
          cartilage_modulus:
            type: object
            description: "Range of the costal cartilage's E (factors on 50 MPa): 5-200 MPa, indentation to calcified."
            additionalProperties: false
            default: {}
            properties:
              low: {type: number, default: 0.1, description: "Lowest factor on the baseline (> 0)."}
              high: {type: number, default: 4.0, description: "Highest factor on the baseline (> low)."}
              log: {type: boolean, default: true, description: "true: uniform in log10 of the factor (a range spanning decades); false: uniform in the factor."}
          joint_stiffness_scale:
            type: object
            description: "Range of lambda, the costovertebral curves' scale (factors on the model's curves)."
            additionalProperties: false
            default: {}
            properties:
              low: {type: number, default: 0.1, description: "Lowest factor on the baseline (> 0)."}
              high: {type: number, default: 10.0, description: "Highest factor on the baseline (> low)."}
              log: {type: boolean, default: true, description: "true: uniform in log10 of the factor (a range spanning decades); false: uniform in the factor."}
          sternum_modulus:
            type: object
            description: "Range of the sternum cortical E (factors on 11.5 GPa)."
            additionalProperties: false
            default: {}
            properties:
              low: {type: number, default: 0.5, description: "Lowest factor on the baseline (> 0)."}
              high: {type: number, default: 1.5, description: "Highest factor on the baseline (> low)."}
              log: {type: boolean, default: false, description: "true: uniform in log10 of the factor (a range spanning decades); false: uniform in the factor."}
          cortical_modulus:
            type: object
            description: "Range of the rib cortical E (factors on 13.9 GPa, Li 2010b's +-30 %)."
            additionalProperties: false
            default: {}
            properties:
              low: {type: number, default: 0.7, description: "Lowest factor on the baseline (> 0)."}
              high: {type: number, default: 1.3, description: "Highest factor on the baseline (> low)."}
              log: {type: boolean, default: false, description: "true: uniform in log10 of the factor (a range spanning decades); false: uniform in the factor."}
          cortical_thickness_scale:
            type: object
            description: "Range of a scale on the rib cortical shells' mapped thickness (Li 2010b's +-30 %)."
            additionalProperties: false
            default: {}
            properties:
              low: {type: number, default: 0.7, description: "Lowest factor on the baseline (> 0)."}
              high: {type: number, default: 1.3, description: "Highest factor on the baseline (> low)."}
              log: {type: boolean, default: false, description: "true: uniform in log10 of the factor (a range spanning decades); false: uniform in the factor."}
  ribcage_loading:
    type: object
    description: >
      The whole-ribcage point loading (the paper's third validation stage, Figure 9; ribwork.models.ribcage_loading,
      ribcage_loading_run): T1-T12 fixed, a rigid spherical segment glued at a site of data/studies/ribcage_sites.csv,
      a rigid flat plate pushing it along the site's surface normal to depth_fraction of the chest depth there; time
      scaled (speed / test_speed, Cowper-Symonds C x the same factor) and mass scaled. An opt-in target.
    additionalProperties: false
    default: {}
    properties:
      sites:
        type: array
        items: {type: string}
        default: [upper_sternum]
        description: "The sites the study target runs."
      speed:
        type: number
        default: 0.5
        description: "mm/ms of the plate after the ramp (the time-scaled run)."
      test_speed:
        type: number
        default: 0.002
        description: "mm/ms (= 2 mm/s), the test's speed."
      ramp_time:
        type: number
        default: 25.0
        description: "ms over which the plate's speed rises from 0 (half cosine)."
      depth_fraction:
        type: number
        default: 0.15
        description: "The plate travels this fraction of the chest depth at the site."
      sphere_radius:
        type: number
        default: 12.7
        description: "mm, radius of the Delrin sphere the segment is cut from (assumed: 1 inch diameter)."
      footprint_radius:
        type: number
        default: 8.0
        description: "mm, radius of the segment's glued base."
      search_radius:
        type: number
        default: 5.0
        description: "mm around the sternal site's antero-posterior line searched for its surface node."
      depth_band:
        type: number
        default: 5.0
        description: "mm above and below the site within which the vertebral bodies' anterior surface is taken."
      dome_element_size:
        type: number
        default: 1.5
        description: "mm, edge of the segment's rigid shells."
      plate_size:
        type: number
        default: 40.0
        description: "mm, edge of the square plate."
      plate_element_size:
        type: number
        default: 4.0
        description: "mm, edge of the plate's rigid shells."
      plate_gap:
        type: number
        default: 0.0
        description: "mm between the plate and the segment's apex at the start (0: the ramp starts in contact, no impact)."
      contact_sfs:
        type: number
        default: 1.0
        description: "Penalty scale SFS of the plate-segment contact (frictionless)."
      tssfac:
        type: number
        default: 0.9
        description: "*CONTROL_TIMESTEP TSSFAC."
      mass_scaling_dt:
        type: number
        default: 0.0005
        description: "ms (DT2MS = -value; 0 = none)."
      output_interval:
        type: number
        default: 0.05
        description: "ms between force, energy, rigid-body and landmark samples."
      snapshots:
        type: integer
        minimum: 1
        default: 4
        description: "Deformed-shape states over the run (VTU and d3plot); the last is the ribcage at full load."
      fit_low:
        type: number
        default: 0.2
        description: "Lower end of the stiffness fit (the least-squares slope of force on travel), a fraction of the largest travel reached."
      fit_high:
        type: number
        default: 0.8
        description: "Upper end of the stiffness fit, a fraction of the largest travel reached (the linear part; stated in the summary)."
      energy_tolerance:
        type: number
        default: 0.02
        description: "Largest |energy balance error| (fraction of the external work) of a passed run."
      kinetic_limit:
        type: number
        default: 0.05
        description: "Kinetic / internal energy under which a run must fall, and stay, before the stiffness window to count as quasi-static."
      end_time:
        type: number
        default: 0.0
        description: "ms; > 0 stops the run there (short of the target travel), 0 = to the target."
