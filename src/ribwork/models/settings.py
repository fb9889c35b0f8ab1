"""Settings of the model-building stage: one dataclass per configuration section, the only place a
default lives. ``src/ribwork/schemas/models.schema.yaml`` repeats the defaults for the configuration
loader; a test checks that the two agree. Units: mm, ms, kg, kN, GPa.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ribwork.errors import RibworkInputError
from ribwork.settings import SectionSettings


@dataclass(frozen=True)
class SmokeSettings:
    """The smoke run: the whole ribcage, vertebrae held, a small sternal load ramped over the run."""

    end_time: float = 0.1  # ms of simulated time (the whole ribcage costs ~5e3 s per simulated ms here)
    sternal_force: float = 0.1  # kN, total, toward posterior (-y), spread over the sternum's nodes
    output_interval: float = 0.005  # ms between energy samples (glstat)
    energy_tolerance: float = 0.01  # largest |energy balance error| accepted, fraction of the peak energy


RIB_SEGMENT_RATES = ("dynamic", "quasi_static")


@dataclass(frozen=True)
class MeshConvergenceSettings:
    """The rib segment's mesh convergence: chosen levels rerun on the mesh another configuration's ``meshing`` and
    ``thickness`` sections build from the workflow's own surfaces and thickness atlas (so only the discretisation
    changes), their force at one end-to-end displacement compared with the workflow mesh's."""

    levels: list[int] = field(default_factory=lambda: [4, 8])  # rib levels compared; [] for none
    rate: str = "dynamic"  # the rate of the compared runs (the dynamic run reaches 20 mm soonest)
    displacement: float = 20.0  # mm of end-to-end displacement at which the forces are compared
    tolerance: float = 0.05  # largest |force difference| there, fraction of the workflow mesh's force
    # the configuration whose meshing and thickness sections build the other mesh (relative to the repository)
    mesh_config: str = "workflow/config/quick.yaml"


@dataclass(frozen=True)
class RibSegmentSettings:
    """The isolated-rib A-P bending test (Kindig 2009): one rib level alone, potted ends rigid, pinned to
    brackets, the anterior bracket driven along d. The same set-up serves every level."""

    side: str = "L"  # which rib of each level is tested (L or R; the mesh is symmetric)
    velocity: float = 1.0  # mm/ms (= m/s) of the anterior bracket along d after the ramp (dynamic rate)
    # the quasi-static test (2 mm/s) is run time-scaled at quasi_static_velocity, with the Cowper-Symonds C
    # multiplied by the same factor so that strain rate / C, hence the rate effect, is the test's. At 1 mm/ms the
    # rib's force where it yields still depends on the speed (rib 2, default mesh: the scaling check 3.7 % off at
    # 15 mm, past its 3 % tolerance); at 0.5 mm/ms it passes (docs/rib-segment-scaling.md)
    quasi_static_velocity: float = 0.5  # mm/ms of the time-scaled quasi-static run
    quasi_static_test_velocity: float = 0.002  # mm/ms (= 2 mm/s), the test's quasi-static speed
    quasi_static_ramp_time: float = 10.0  # ms of the quasi-static run's speed ramp (longer than the rib's period)
    rates: list[str] = field(default_factory=lambda: ["dynamic", "quasi_static"])  # rates the workflow runs
    # the quasi-static evidence: one level rerun with the time scaling and the mass scaling halved, to this D
    # rib 2, the shortest and stiffest tested rib, has the most kinetic energy per internal energy: the worst case
    scaling_check_level: int = 2  # 0: no check
    scaling_check_displacement: float = 15.0  # mm of end-to-end displacement compared (rib 2's corridor: 14.7)
    # the calibration protocol: one level, one rate, the range of data/materials/calibration_ranges.csv
    calibration_level: int = 4  # 0: no calibration, every level blind with the data's values
    calibration_rate: str = "dynamic"
    calibration_points: int = 3  # runs evenly spaced over the range, both ends included
    ramp_time: float = 2.0  # ms over which the dynamic run's speed rises from 0 (half cosine)
    displacement_margin: float = 0.15  # run to the corridor's end displacement x (1 + margin)
    max_displacement: float = 60.0  # mm of end-to-end displacement run on a level without a corridor
    end_time: float = 0.0  # ms; > 0 stops every run there (short checks: the quick configuration), 0 = run in full
    bracket_size: float = 10.0  # mm, edge of the rigid cube of each bracket
    pin_half_length: float = 5.0  # mm, half the distance between the two node pairs of each revolute joint
    end_fraction: float = 0.02  # nodes within this fraction of s of each rib end give the pin position
    path_stations: int = 40  # stations along s of the rib's centroidal path (major plane fit)
    tssfac: float = 0.9  # *CONTROL_TIMESTEP TSSFAC of the rib-segment runs
    mass_scaling_dt: float = 5.0e-4  # ms (DT2MS = -value; 0 = none): adds about 3 % of the rib's mass (level 4)
    output_interval: float = 0.05  # ms between force, energy and rigid-body samples
    cfc: float = 60.0  # SAE J211 channel frequency class of the force filter (Hz)
    energy_tolerance: float = 0.05  # largest |energy balance error| (fraction of the external work) of a passed run
    levels: list[int] = field(default_factory=lambda: [2, 3, 4, 5, 6, 7, 8, 9, 10])  # rib levels the workflow runs (dynamic)
    mesh_convergence: MeshConvergenceSettings = field(default_factory=MeshConvergenceSettings)


RIB_RING_PARAMETERS = ("cartilage_modulus", "joint_stiffness_scale", "sternum_modulus")
# every factor a rib-ring deck applies: the paper's three and the global study's two more
RIB_RING_FACTORS = (*RIB_RING_PARAMETERS, "cortical_modulus", "cortical_thickness_scale")


@dataclass(frozen=True)
class FactorRange:
    """The range of one parameter of the global study, as factors on the baseline deck's value; ``log``: sampled
    uniformly in log10 of the factor (ranges spanning decades), otherwise uniformly in the factor."""

    low: float
    high: float
    log: bool


@dataclass(frozen=True)
class MorrisSettings:
    """The global sensitivity study of the rib ring on the study level: Morris elementary effects (SALib's sampler
    and analyser) of the final loader force over the ranges of the k parameters in ``factors`` (up to five), every
    sample one rib-ring case (``morris_000`` ...), so the workflow runs them side by side. Costs ``trajectories`` x
    (k + 1) ring runs."""

    enabled: bool = False  # the default mesh's ring run costs ~280 s CPU: 10 trajectories are ~4.7 h, a cluster's job
    trajectories: int = 10  # r: Morris trajectories (one-at-a-time paths through the grid), each k + 1 runs
    # the k parameters varied (the others stay at the baseline): all five by default
    factors: tuple[str, ...] = RIB_RING_FACTORS
    grid_levels: int = 4  # p: levels of the Morris grid in each parameter's range (SALib's num_levels), even
    seed: int = 20100101  # of SALib's sampler and of the bootstrap of mu* (same samples, same numbers)
    num_resamples: int = 1000  # bootstrap resamples of the mu* confidence interval
    confidence_level: float = 0.95  # of the mu* confidence interval
    # Ranges as factors on the baseline deck (literature.md section 8):
    # cartilage 50 MPa baseline: Weber 2021 indentation 11-15 MPa (low end 5 MPa, mean - 1 SD), calcification
    # stiffens segments x2.3-3.8 (Forman & Kent 2014), so 5-200 MPa; spans decades: log-uniform.
    cartilage_modulus: FactorRange = field(default_factory=lambda: FactorRange(0.1, 4.0, True))
    # lambda: the joint curves are not retrieved literature and the paper's own study went x100 and /100; the
    # subject-to-subject spread of costovertebral ROM (Lebschy 2024: 6.4-20.9 deg around 13.2) is about x2 either
    # way, widened to a decade for the curves' own uncertainty; log-uniform.
    joint_stiffness_scale: FactorRange = field(default_factory=lambda: FactorRange(0.1, 10.0, True))
    # sternum cortical E 11.5 GPa baseline, recalled 10-12 GPa; no sternal coupon data retrieved, so the spread of
    # rib cortical coupons (below) widened to +-50 %.
    sternum_modulus: FactorRange = field(default_factory=lambda: FactorRange(0.5, 1.5, False))
    # rib cortical E 13.9 GPa (Kemper 2005); Li 2010b's sensitivity study used +-30 % on the cortical parameters
    cortical_modulus: FactorRange = field(default_factory=lambda: FactorRange(0.7, 1.3, False))
    # the rib cortical shells' mapped thickness: Li 2010b's +-30 %, about the subject-to-subject spread of rib-6
    # cortical area (Holcombe 2019's 33 subjects, +-1 SD corridors)
    cortical_thickness_scale: FactorRange = field(default_factory=lambda: FactorRange(0.7, 1.3, False))

    @property
    def ranges(self) -> dict[str, FactorRange]:
        """The varied parameters' ranges, in the order of ``factors``."""
        return {name: getattr(self, name) for name in self.factors}

    @property
    def samples(self) -> int:
        """Runs of the study: r trajectories of k + 1 points each."""
        return self.trajectories * (len(self.factors) + 1)

    def check(self, where: str) -> None:
        if self.trajectories < 2:
            raise RibworkInputError(f"{where}: 'rib_ring.morris.trajectories' = {self.trajectories}: Morris needs at "
                                    "least 2 trajectories for a spread (sigma) of the elementary effects")
        if self.grid_levels < 2 or self.grid_levels % 2:
            raise RibworkInputError(f"{where}: 'rib_ring.morris.grid_levels' = {self.grid_levels}: give an even "
                                    "number >= 2 (4 is usual), so every step is half the range")
        unknown = [name for name in self.factors if name not in RIB_RING_FACTORS]
        if unknown or len(self.factors) < 2 or len(set(self.factors)) != len(self.factors):
            raise RibworkInputError(f"{where}: 'rib_ring.morris.factors' = {list(self.factors)}: list at least two of "
                                    f"{', '.join(RIB_RING_FACTORS)}, each once")
        if self.num_resamples < 1 or not 0 < self.confidence_level < 1:
            raise RibworkInputError(f"{where}: 'rib_ring.morris.num_resamples' must be >= 1 and "
                                    "'rib_ring.morris.confidence_level' lie in (0, 1)")
        for name, rng in self.ranges.items():
            if not rng.low > 0:
                raise RibworkInputError(f"{where}: 'rib_ring.morris.{name}.low' = {rng.low}: the range is of factors "
                                        "on the baseline, so each must be > 0 (e.g. 0.1)")
            if not rng.high > rng.low:
                raise RibworkInputError(f"{where}: 'rib_ring.morris.{name}': low {rng.low} must be below high "
                                        f"{rng.high}; give the range's factors in increasing order")


@dataclass(frozen=True)
class RibRingSettings:
    """The rib-ring test (Kindig 2010; the paper's Figure 4): both ribs of a level, their cartilages and a cut
    sternal section, the vertebra fixed, an L-shaped rigid loader pushing the section posteriorly. The paper's
    loading is quasi-static; the run is time scaled (faster by ``time_scale``) and mass scaled, the Cowper-Symonds
    C multiplied by ``time_scale`` so the rate effect stays the test's."""

    displacement: float = 22.0  # mm of loader travel (the paper's final displacement)
    test_time: float = 110.0  # ms at which the paper's loader reaches that displacement
    time_scale: float = 20.0  # the run reaches the displacement this many times sooner than the test
    ramp_fraction: float = 0.2  # the loader's speed rises as a half cosine over this fraction of the run
    sternal_cut: float = 0.5  # sternum cut this fraction of the way to the neighbouring levels' attachments
    loader_gap: float = 0.2  # mm between each plate and the sternal section at the start
    plate_margin: float = 10.0  # mm the plates reach beyond the section (and beyond the travel, the bottom plate)
    plate_element_size: float = 4.0  # mm, edge of the loader's rigid shells
    contact_sfs: float = 1.0  # penalty scale SFS of the loader contact (frictionless: the solver's contact has FS = 0)
    tssfac: float = 0.9  # *CONTROL_TIMESTEP TSSFAC of the ring runs
    mass_scaling_dt: float = 5.0e-4  # ms (DT2MS = -value; 0 = none)
    output_interval: float = 0.05  # ms between force, energy and rigid-body samples
    final_window: float = 1.0  # mm: the final force is the mean resultant over the last this much of the travel
    snapshots: int = 20  # deformed-shape states over the run (the pictures take those nearest 0, 1/2, 1 of the travel)
    energy_tolerance: float = 0.05  # largest |energy balance error| (fraction of the external work) of a passed run
    kinetic_limit: float = 0.05  # kinetic / internal energy a quasi-static run stays under where it is read
    rate_tolerance: float = 0.03  # largest |final force change| when the time scale is halved
    study_level: int = 3  # the level of the paper's one-at-a-time study
    levels: list[int] = field(default_factory=lambda: [3])  # rib levels whose baseline ring the workflow runs
    parameters: list[str] = field(default_factory=lambda: list(RIB_RING_PARAMETERS))  # one-at-a-time parameters
    factors: list[float] = field(default_factory=lambda: [100.0, 0.01])  # one-at-a-time factors on each parameter
    rate_check: bool = True  # also run the study level's baseline at half the time scale (the quasi-static check)
    end_time: float = 0.0  # ms; > 0 stops every ring run there (short checks), 0 = the whole travel
    morris: MorrisSettings = field(default_factory=MorrisSettings)  # the global sensitivity study

    def check(self, where: str = "configuration section 'models'") -> None:
        for name in ("displacement", "test_time", "time_scale", "sternal_cut", "plate_margin", "plate_element_size",
                     "contact_sfs", "final_window", "output_interval", "energy_tolerance", "kinetic_limit", "rate_tolerance"):
            if not getattr(self, name) > 0:
                raise RibworkInputError(f"{where}: 'rib_ring.{name}' = {getattr(self, name)} must be > 0")
        if not 0 < self.ramp_fraction < 1 or not 0 < self.tssfac <= 1:
            raise RibworkInputError(f"{where}: 'rib_ring.ramp_fraction' must lie in (0, 1) and 'rib_ring.tssfac' in "
                                    "(0, 1]")
        if self.sternal_cut > 1:
            raise RibworkInputError(f"{where}: 'rib_ring.sternal_cut' = {self.sternal_cut}: the cut lies between "
                                    "this level's attachment and its neighbour's; give a fraction in (0, 1]")
        if self.loader_gap < 0 or self.mass_scaling_dt < 0 or self.end_time < 0 or self.snapshots < 3:
            raise RibworkInputError(f"{where}: rib_ring: 'loader_gap', 'mass_scaling_dt' and 'end_time' must be >= 0 "
                                    "and 'snapshots' >= 3")
        for lv in [self.study_level, *self.levels]:
            if not 1 <= int(lv) <= 10:
                raise RibworkInputError(f"{where}: 'rib_ring.levels' / 'rib_ring.study_level' = {lv}: a rib ring "
                                        "needs the level's cartilages on the sternum; levels 11 and 12 have none "
                                        "(use 1-10)")
        unknown = sorted(set(self.parameters) - set(RIB_RING_PARAMETERS))
        if unknown:
            raise RibworkInputError(f"{where}: 'rib_ring.parameters' has {', '.join(unknown)}; use "
                                    f"{', '.join(RIB_RING_PARAMETERS)}")
        for factor in self.factors:
            if not float(factor) > 0:
                raise RibworkInputError(f"{where}: 'rib_ring.factors' has {factor}; a sensitivity factor must be > 0 "
                                        "(e.g. 100 and 0.01)")
        self.morris.check(where)


@dataclass(frozen=True)
class RibcageLoadingSettings:
    """The whole-ribcage point loading (the paper's third validation stage, Figure 9): T1-T12 fixed, a rigid
    spherical segment glued at a site of data/studies/ribcage_sites.csv, a rigid flat plate pushing it along the
    site's surface normal to ``depth_fraction`` of the chest depth there. The test's 2 mm/s is run time scaled
    (``speed`` / ``test_speed``) and mass scaled, the Cowper-Symonds C multiplied by the same factor."""

    sites: list[str] = field(default_factory=lambda: ["upper_sternum"])  # the sites the study target runs
    # measured on the quick mesh at the upper sternum: after a 2 ms ramp kinetic energy was 3.4 x the internal
    # energy at both 1 and 0.1 mm/ms (the plate force rings with a period of about 2.4 ms); inside a 10 ms ramp
    # about 0.12 kg moved with the plate and the force rose at about 23 N/mm. Kinetic under 5 % of internal energy
    # at the ramp's end then needs a ramp of 20 ms or more whatever the speed (the ramp travels V t_ramp / 2): 25 ms,
    # and 0.5 mm/ms keeps it under 5 % afterwards (an estimate from those runs: not yet run to the target)
    speed: float = 0.5  # mm/ms of the plate after the ramp (the time-scaled run)
    test_speed: float = 0.002  # mm/ms (= 2 mm/s), the test's speed
    ramp_time: float = 25.0  # ms over which the plate's speed rises from 0 (half cosine)
    depth_fraction: float = 0.15  # the plate travels this fraction of the chest depth at the site
    sphere_radius: float = 12.7  # mm, radius of the Delrin sphere the segment is cut from (assumed: 1 inch diameter)
    footprint_radius: float = 8.0  # mm, radius of the segment's glued base
    search_radius: float = 5.0  # mm around the sternal site's antero-posterior line searched for its surface node
    depth_band: float = 5.0  # mm above and below the site within which the vertebral bodies' anterior surface is taken
    dome_element_size: float = 1.5  # mm, edge of the segment's rigid shells
    plate_size: float = 40.0  # mm, edge of the square plate
    plate_element_size: float = 4.0  # mm, edge of the plate's rigid shells
    plate_gap: float = 0.0  # mm between the plate and the apex at the start (0: the ramp starts in contact, no impact)
    contact_sfs: float = 1.0  # penalty scale SFS of the plate-segment contact (frictionless)
    tssfac: float = 0.9  # *CONTROL_TIMESTEP TSSFAC
    mass_scaling_dt: float = 5.0e-4  # ms (DT2MS = -value; 0 = none)
    output_interval: float = 0.05  # ms between force, energy, rigid-body and landmark samples
    snapshots: int = 4  # deformed-shape states over the run (the figure draws the last: the ribcage at full load)
    fit_low: float = 0.2  # the stiffness is the least-squares slope of force on travel between these fractions
    fit_high: float = 0.8  # of the largest travel reached (the linear part; stated in the summary)
    energy_tolerance: float = 0.02  # largest |energy balance error| (fraction of the external work) of a passed run
    kinetic_limit: float = 0.05  # kinetic / internal energy a quasi-static run stays under where it is read
    end_time: float = 0.0  # ms; > 0 stops the run there (short of the target travel), 0 = to the target

    def check(self, where: str = "configuration section 'models'") -> None:
        for name in ("speed", "test_speed", "ramp_time", "depth_fraction", "sphere_radius", "footprint_radius",
                     "search_radius", "depth_band", "dome_element_size", "plate_size", "plate_element_size",
                     "contact_sfs", "output_interval", "energy_tolerance", "kinetic_limit"):
            if not getattr(self, name) > 0:
                raise RibworkInputError(f"{where}: 'ribcage_loading.{name}' = {getattr(self, name)} must be > 0")
        if not self.footprint_radius < self.sphere_radius:
            raise RibworkInputError(f"{where}: 'ribcage_loading.footprint_radius' ({self.footprint_radius}) must be "
                                    f"smaller than 'sphere_radius' ({self.sphere_radius}): the glued base is a "
                                    "section of the sphere")
        if not 0 < self.depth_fraction < 1 or not 0 < self.tssfac <= 1 or not 0 <= self.fit_low < self.fit_high <= 1:
            raise RibworkInputError(f"{where}: ribcage_loading: 'depth_fraction' must lie in (0, 1), 'tssfac' in "
                                    "(0, 1] and 0 <= 'fit_low' < 'fit_high' <= 1")
        if self.plate_gap < 0 or self.mass_scaling_dt < 0 or self.end_time < 0 or self.snapshots < 1:
            raise RibworkInputError(f"{where}: ribcage_loading: 'plate_gap', 'mass_scaling_dt' and 'end_time' must be "
                                    ">= 0 and 'snapshots' >= 1")


@dataclass(frozen=True)
class ModelSettings(SectionSettings):
    """How the mesh, the thickness and the materials become one deck (built from the configuration's
    section by :meth:`SectionSettings.from_config`: unknown keys refused by name, partial sub-sections
    completed from these defaults)."""

    SECTION = "models"

    tssfac: float = 0.9  # time step scale factor (*CONTROL_TIMESTEP TSSFAC)
    mass_scaling_dt: float = 2.0e-4  # ms; elements below it get mass (DT2MS = -value); 0 = none
    hourglass_ihq: int = 4  # *HOURGLASS IHQ of the deformable parts (4: Flanagan-Belytschko stiffness)
    hourglass_qm: float = 0.05  # *HOURGLASS QM
    # the costal cartilage's hexahedra bend through their hourglass modes (one or two elements through the
    # cartilage): IHQ 6 (Belytschko-Bindeman assumed strain) with QM 1 bends an elastic element correctly
    cartilage_hourglass_ihq: int = 6  # *HOURGLASS IHQ of the cartilage hexahedra (their own card)
    cartilage_hourglass_qm: float = 1.0  # its QM
    shell_nip: int = 3  # through-thickness integration points of the shells (*SECTION_SHELL NIP)
    sternum_cortical_thickness: float = 1.0  # mm, sternum cortical shells (no map; recalled order)
    intercostal_thickness: float = 3.0  # mm, the paper's "3-mm layer" of intercostal shells
    disc_thickness: float = 1.0  # mm, the intervertebral disc perimeter shells
    surface_shell_thickness: float = 0.5  # mm, surface shells of parts meshed as solids too (cartilage)
    costovertebral_lambda: float = 1.0  # the paper's lambda on the costovertebral curves (x the data's)
    intervertebral_lambda: float = 1.0  # scale on the intervertebral curves (x the data's)
    tie_distance: float = 2.0  # mm; nodes of a cartilage end this close to the face it meets are tied (gap closed)
    smoke: SmokeSettings = field(default_factory=SmokeSettings)
    rib_segment: RibSegmentSettings = field(default_factory=RibSegmentSettings)
    rib_ring: RibRingSettings = field(default_factory=RibRingSettings)
    ribcage_loading: RibcageLoadingSettings = field(default_factory=RibcageLoadingSettings)

    def check(self, where: str = "configuration section 'models'") -> None:
        positive = {"tssfac": self.tssfac, "sternum_cortical_thickness": self.sternum_cortical_thickness,
                    "intercostal_thickness": self.intercostal_thickness, "disc_thickness": self.disc_thickness,
                    "surface_shell_thickness": self.surface_shell_thickness,
                    "costovertebral_lambda": self.costovertebral_lambda,
                    "intervertebral_lambda": self.intervertebral_lambda, "tie_distance": self.tie_distance,
                    "smoke.end_time": self.smoke.end_time, "smoke.output_interval": self.smoke.output_interval,
                    "smoke.energy_tolerance": self.smoke.energy_tolerance}
        for name, value in positive.items():
            if not value > 0:
                raise RibworkInputError(f"{where}: '{name}' = {value} must be > 0")
        seg = self.rib_segment
        for name in ("velocity", "ramp_time", "max_displacement", "bracket_size", "pin_half_length", "end_fraction",
                     "output_interval", "cfc", "energy_tolerance", "quasi_static_velocity",
                     "quasi_static_test_velocity", "quasi_static_ramp_time", "scaling_check_displacement"):
            if not getattr(seg, name) > 0:
                raise RibworkInputError(f"{where}: 'rib_segment.{name}' = {getattr(seg, name)} must be > 0")
        unknown_rates = sorted(set(seg.rates) - set(RIB_SEGMENT_RATES))
        if unknown_rates or not seg.rates:
            raise RibworkInputError(f"{where}: 'rib_segment.rates' = {seg.rates}: use one or more of "
                                    f"{', '.join(RIB_SEGMENT_RATES)}")
        if seg.calibration_level and (not 2 <= seg.calibration_level <= 10 or seg.calibration_rate not in seg.rates
                                      or seg.calibration_points < 2):
            raise RibworkInputError(f"{where}: rib_segment: 'calibration_level' = {seg.calibration_level} must be a "
                                    "level with a corridor (2-10) or 0 (none), 'calibration_rate' "
                                    f"({seg.calibration_rate!r}) one of 'rates' ({seg.rates}), and "
                                    f"'calibration_points' ({seg.calibration_points}) at least 2")
        if seg.scaling_check_level and not 1 <= seg.scaling_check_level <= 12:
            raise RibworkInputError(f"{where}: 'rib_segment.scaling_check_level' = {seg.scaling_check_level}: a rib "
                                    "level 1-12, or 0 for no quasi-static scaling check")
        if seg.side not in ("L", "R"):
            raise RibworkInputError(f"{where}: 'rib_segment.side' = {seg.side!r}; use L or R")
        if not 0 < seg.tssfac <= 1 or seg.mass_scaling_dt < 0 or seg.displacement_margin < 0 or seg.end_time < 0:
            raise RibworkInputError(f"{where}: rib_segment: 'tssfac' must lie in (0, 1], 'mass_scaling_dt', "
                                    "'displacement_margin' and 'end_time' must be >= 0")
        if seg.path_stations < 5 or any(not 1 <= lv <= 12 for lv in seg.levels):
            raise RibworkInputError(f"{where}: rib_segment: 'path_stations' must be >= 5 and 'levels' rib levels "
                                    "1-12")
        conv = seg.mesh_convergence
        if (any(not 1 <= lv <= 12 for lv in conv.levels) or conv.rate not in RIB_SEGMENT_RATES
                or not conv.displacement > 0 or not 0 < conv.tolerance < 1 or not conv.mesh_config):
            raise RibworkInputError(f"{where}: rib_segment.mesh_convergence: 'levels' ({conv.levels}) must be rib "
                                    f"levels 1-12, 'rate' ({conv.rate!r}) one of {', '.join(RIB_SEGMENT_RATES)}, "
                                    f"'displacement' ({conv.displacement}) > 0 mm, 'tolerance' ({conv.tolerance}) "
                                    "in (0, 1) and 'mesh_config' a configuration file")
        self.rib_ring.check(where)
        self.ribcage_loading.check(where)
        if not 0 < self.tssfac <= 1:
            raise RibworkInputError(f"{where}: 'tssfac' = {self.tssfac} must lie in (0, 1]")
        if self.mass_scaling_dt < 0:
            raise RibworkInputError(f"{where}: 'mass_scaling_dt' = {self.mass_scaling_dt} must be >= 0 (ms; "
                                    "0 = no mass scaling)")
        if self.hourglass_ihq not in (1, 2, 3, 4, 5):
            raise RibworkInputError(f"{where}: 'hourglass_ihq' = {self.hourglass_ihq}; use 1-3 (viscous) or 4-5 "
                                    "(stiffness)")
        if self.cartilage_hourglass_ihq not in (1, 2, 3, 4, 5, 6):
            raise RibworkInputError(f"{where}: 'cartilage_hourglass_ihq' = {self.cartilage_hourglass_ihq}; use 1-3 "
                                    "(viscous), 4-5 (FB stiffness) or 6 (assumed strain, with QM 1)")
        if not self.cartilage_hourglass_qm > 0:
            raise RibworkInputError(f"{where}: 'cartilage_hourglass_qm' = {self.cartilage_hourglass_qm} must be > 0 "
                                    "(1 with IHQ 6)")
        if not 1 <= self.shell_nip <= 10:
            raise RibworkInputError(f"{where}: 'shell_nip' = {self.shell_nip} must lie in 1..10")
