//! Every number the paper fixes, in one place.
//!
//! Each constant cites the paper's section. Numbers the paper leaves open (robot speeds,
//! disk radii, cell sizes, frame rates, the agent's rules beyond the paper) live beside the
//! code that chooses them. `docs/NUMBERS.md` lists both kinds, with units and reasons, in
//! tables that `tests/numbers.rs` checks against the code.

// --- Sec. "The Scale Law" -------------------------------------------------------------

/// Minimum pixel extent px_min at which the detector separates a target from clutter.
pub const PX_MIN: f32 = 30.0;
/// Below this extent the false-positive discriminator is at chance.
pub const PX_CHANCE: f32 = 20.0;
/// The discriminator's accuracy at chance (below [`PX_CHANCE`]).
pub const CHANCE_ACCURACY: f32 = 0.51;

// --- Sec. "Scale-Derived Search Parameters" -------------------------------------------

/// Lowest altitude of the flight-safety band a_min, metres.
pub const ALTITUDE_MIN_M: f32 = 6.0;
/// Highest altitude of the flight-safety band a_max, metres.
pub const ALTITUDE_MAX_M: f32 = 25.0;
/// Clearance kept above a canopy or structure the UAV must fly over, metres.
pub const OVERHEAD_CLEARANCE_M: f32 = 4.0;
/// Camera decline on canopy tiers, degrees below the horizon.
pub const CANOPY_CAMERA_DECLINE_DEG: f32 = 60.0;
/// Floor of the sweep spacing s = max(4 m, 0.75 R_max), metres.
pub const SWEEP_SPACING_MIN_M: f32 = 4.0;
/// Factor of R_max in the sweep spacing.
pub const SWEEP_SPACING_FACTOR: f32 = 0.75;
/// Cap of the UGV's sensing radius min(R_max, 15 m), metres.
pub const UGV_SENSING_RADIUS_MAX_M: f32 = 15.0;
/// Blind bit threshold: beta = 1 when d(a) < 2 m at the lowest safe altitude.
pub const BLIND_DISK_RADIUS_M: f32 = 2.0;
/// The visible fraction at which an empty sweep triggers lowering nu.
pub const NU_LOWERING_AT: f32 = 0.5;
/// The visible fraction nu is lowered to (the paper's 30% example).
pub const NU_FLOOR: f32 = 0.3;

// --- Sec. "Reward and Objective" ------------------------------------------------------

/// UAV arrival radius r_uav, metres.
pub const ARRIVAL_RADIUS_UAV_M: f32 = 10.0;
/// UGV arrival radius r_ugv, metres.
pub const ARRIVAL_RADIUS_UGV_M: f32 = 5.0;
/// Dwell tau_d both robots must hold inside their radii, seconds.
pub const DWELL_S: f32 = 10.0;
/// Mission budget T_max in simulated seconds.
pub const MISSION_BUDGET_S: f32 = 900.0;

// --- Sec. "Evidential Belief" ---------------------------------------------------------

/// Distinct observer poses a ray track needs to be committable.
pub const TRACK_MIN_POSES: usize = 2;
/// Minimum baseline between those poses, metres.
pub const TRACK_MIN_BASELINE_M: f32 = 5.0;
/// Maximum triangulation uncertainty of a committable track, metres.
pub const TRACK_MAX_SIGMA_M: f32 = 4.0;
/// Ridge gain kappa = 0.30 clip(conf / 0.4, 0.2, 1).
pub const RIDGE_KAPPA: f32 = 0.30;
/// Perpendicular width sigma_perp of the ridge, metres.
pub const RIDGE_SIGMA_PERP_M: f32 = 3.0;
/// Along-ray extent of the ridge, metres.
pub const RIDGE_ALONG_M: (f32, f32) = (3.0, 45.0);
/// Radius of a blacklisted site's footprint, metres. Our reading of the paper's "6 m
/// footprint" as 6 m across, a deviation from the reading as a radius (the paper calls the
/// camera's half-width its "ground footprint", which favours a radius): with 6 m, a
/// rejected site shut out every track within 6 m of it, true targets beside a phantom
/// included (lite farm seed 124: the farmer, tracked 5.2 m from a rejected sighting and
/// committable from 108 s on, never led; `tests/regression_blacklist_footprint.rs`). At
/// 3 m the footprints of neighbouring sites of the 6 m triage grid touch and do not
/// overlap.
pub const BLACKLIST_RADIUS_M: f32 = 3.0;
/// A site not approached within this distance is UNREACHED, metres.
pub const UNREACHED_RADIUS_M: f32 = 4.0;

// --- Sec. "Arrival Gate, Committed Hold and Veto" --------------------------------------

/// Hold standoff on the ray from the target, metres.
pub const HOLD_STANDOFF_M: f32 = 2.5;
/// Partner co-located without success for this long vetoes the hold, seconds.
pub const VETO_COLOCATED_S: f32 = 20.0;
/// Nothing-detected veto: time on station without fresh goal evidence, seconds.
pub const VETO_NOTHING_S: f32 = 30.0;
/// Radius for fresh goal evidence in the nothing-detected veto, metres.
pub const VETO_EVIDENCE_RADIUS_M: f32 = 6.0;

// --- Sec. "Role Assignment Derived from the Law" ---------------------------------------

/// Triage container grid, metres.
pub const TRIAGE_GRID_M: f32 = 6.0;
/// One triage LEAD per this many seconds.
pub const TRIAGE_LEAD_PERIOD_S: f32 = 25.0;
/// Escort standoff from the UGV, metres.
pub const ESCORT_STANDOFF_M: f32 = 8.0;
/// Lead refine window, seconds.
pub const REFINE_WINDOW_S: f32 = 75.0;
/// Height-map cell for route guidance, metres.
pub const HEIGHT_MAP_CELL_M: f32 = 0.5;
/// Height above which a height-map cell is an obstacle, metres.
pub const OBSTACLE_HEIGHT_M: f32 = 0.4;
/// Route guide's standoff from the target, metres.
pub const GUIDE_STANDOFF_M: f32 = 3.5;

// --- Sec. "Ground Search Policy", "Control Loop", "Language Protocol" ------------------

/// Goal-directed ground routes end at the reachable cell within this distance, metres.
pub const ROUTE_END_RADIUS_M: f32 = 4.5;
/// Travel horizon of the value-ordered sweep, metres.
pub const SWEEP_HORIZON_M: f32 = 40.0;
/// Reflex loop period, seconds (1 Hz).
pub const REFLEX_PERIOD_S: f32 = 1.0;
/// [POSITION] heartbeat period, seconds.
pub const HEARTBEAT_PERIOD_S: f32 = 8.0;
/// Turns after which the agent degrades to reflex-only.
pub const MAX_PLANNER_TURNS: u32 = 80;
