//! The agent's own numbers: every constant the reflex uses where the paper is silent (the
//! paper's constants live in [`crate::paper`]). A new rule's number goes here, with a row in
//! `docs/NUMBERS.md` (a test checks the two agree).

use crate::paper::HEARTBEAT_PERIOD_S;

// --- Leads -----------------------------------------------------------------------------

/// A site within this of one already inspected counts as inspected, metres.
pub const INSPECTED_RADIUS_M: f32 = 3.0;
/// The UGV takes its own uncommitted sighting as a lead when the track is this close and
/// has a ray from within this range, metres.
pub const CLOSE_SIGHTING_M: f32 = 12.0;
/// A lead's score loses this per metre of distance (own tracks), per metre.
pub const LEAD_DISTANCE_PENALTY_PER_M: f32 = 0.01;
/// While an operator redirect is in force, partner leads farther than this from both the
/// redirect target and the UGV wait, metres.
pub const REDIRECT_LEAD_RADIUS_M: f32 = 6.0;

// --- Sweep -----------------------------------------------------------------------------

/// A sweep point, random goal or redirect target within this is reached, metres.
pub const WAYPOINT_REACHED_M: f32 = 3.0;
/// A value-ordered sweep point within this is visited (and the current goal is kept while
/// farther than this), metres.
pub const SWEEP_POINT_VISITED_M: f32 = 2.5;
/// The blind UAV's triage survey lane spacing, metres.
pub const TRIAGE_SURVEY_SPACING_M: f32 = 16.0;
/// A context object adds salience to sweep points within this, metres.
pub const SALIENCE_RADIUS_M: f32 = 12.0;
/// A cue weight adds salience only above this, unitless.
pub const SALIENCE_CUE_FLOOR: f32 = 0.5;
/// A sweep point counts as neared when the robot comes this much closer to it, metres.
pub const SWEEP_PROGRESS_M: f32 = 1.0;
/// A sweep point the robot has come no metre closer to for this long is given up, seconds:
/// the routes only know what the robot has seen, and a point behind rubble can hold a robot
/// at a wall for the rest of a mission.
pub const SWEEP_PATIENCE_S: f32 = 30.0;

// --- Investigation and the gate ----------------------------------------------------------

/// Close-range evidence for the gate: rays from within this planar distance, metres.
pub const GATE_CLOSE_RANGE_UGV_M: f32 = 10.0;
/// Minimum distance between two poses supporting a gate, metres.
pub const GATE_POSE_SEPARATION_M: f32 = 0.8;
/// The height of the point the verifier is asked about, metres.
pub const VERIFY_HEIGHT_M: f32 = 1.0;
/// Verifier rejections (with no confirmation), each asked within the arrival radius at least
/// [`GATE_POSE_SEPARATION_M`] from the last one counted, after which a lead is given up.
pub const GATE_MAX_REJECTIONS: u32 = 3;
/// A holding robot declares [MISSION COMPLETE] only after its own verifier confirmed the
/// site this often (and more often than it rejected it).
pub const DECLARE_CONFIRMATIONS: u32 = 2;
/// Give up on a lead never reached after this long, seconds.
pub const LEAD_TIMEOUT_S: f32 = 60.0;
/// A partner lead's credibility is this to the power of its label's rejections (a
/// VLM-confirmed lead has none): leads of a label that keeps being wrong wait.
pub const CREDIBILITY_DISCOUNT: f32 = 0.7;
/// A partner's [CONVERGE] not reached within this is given up ([UNREACHED]): long enough
/// to cross a 70 m disk and back at the UGV's pace, with detours, seconds.
pub const CONVERGE_TIMEOUT_S: f32 = 240.0;
/// After a [HELP] the lead's clock restarts with this fraction of [`LEAD_TIMEOUT_S`]
/// counted as spent.
pub const HELP_RETRY_FRACTION: f32 = 0.5;
/// Route stalls on one lead after which the UGV asks for [HELP].
pub const HELP_AFTER_STALLS: u32 = 2;
/// A partner's [CONVERGE] is held once within this fraction of the arrival radius.
pub const CONVERGE_HOLD_FRACTION: f32 = 0.8;
/// Beyond this from the site the UGV makes for its approach point (at the hold's standoff);
/// within it, it orbits, metres.
pub const APPROACH_REACHED_M: f32 = 3.4;
/// How far the UGV's approach bearing turns each tick its route parks it short, radians.
pub const APPROACH_TURN_STEP_RAD: f32 = 0.6;
/// An own sighting that brought no fresh ray in this long on site, after a rejection, is
/// ruled out, seconds.
pub const SIGHTING_RECUR_S: f32 = 25.0;
/// The UAV starts its micro-orbit within this of the site, metres.
pub const UAV_ORBIT_START_M: f32 = 6.0;
/// The UAV's micro-orbit: radius (metres), step (radians) and period (seconds).
pub const UAV_ORBIT_RADIUS_M: f32 = 4.0;
/// See [`UAV_ORBIT_RADIUS_M`].
pub const UAV_ORBIT_STEP_RAD: f32 = 0.8;
/// See [`UAV_ORBIT_RADIUS_M`].
pub const UAV_ORBIT_PERIOD_S: f32 = 2.0;
/// The UGV's micro-orbit round a sighting: radius (metres), step (radians), period (seconds).
pub const UGV_ORBIT_RADIUS_M: f32 = 2.8;
/// The UGV's orbit round a triaged container, whose victim may be anywhere inside, metres.
pub const UGV_TRIAGE_ORBIT_RADIUS_M: f32 = 5.0;
/// See [`UGV_ORBIT_RADIUS_M`].
pub const UGV_ORBIT_STEP_RAD: f32 = 0.7;
/// See [`UGV_ORBIT_RADIUS_M`].
pub const UGV_ORBIT_PERIOD_S: f32 = 3.0;
/// An orbit counts a goal ray as a sighting within this beyond the evidence radius, metres.
pub const ORBIT_SIGHTING_MARGIN_M: f32 = 2.0;

// --- Hold --------------------------------------------------------------------------------

/// Hold clock cap, seconds.
pub const HOLD_CAP_S: f32 = 180.0;
/// A holding robot turns to face the site every this long (the UGV turns its park
/// bearing; the UAV, over the site, looks at it afresh), seconds.
pub const HOLD_FACE_PERIOD_S: f32 = 8.0;
/// Each facing turns the park bearing by this, alternately either way, radians.
pub const HOLD_FACE_TURN_RAD: f32 = 0.5;
/// The hold re-estimates its site from tracks seen within this long, seconds.
pub const HOLD_FRESH_S: f32 = 10.0;
/// ... and within this of the site as committed, metres.
pub const HOLD_REESTIMATE_M: f32 = 3.0;
/// A UGV within this of its park point steps toward the site instead, metres.
pub const HOLD_PARKED_M: f32 = 0.3;
/// That step, metres.
pub const HOLD_NUDGE_M: f32 = 0.25;

// --- The blind UAV -------------------------------------------------------------------------

/// A context label is a triage container when its cue weight is at least this.
pub const TRIAGE_CONTAINER_WEIGHT: f32 = 1.0;
/// Containers within this of another count as nested, metres.
pub const TRIAGE_NESTED_RADIUS_M: f32 = 12.0;
/// Triage score per sighting of a container (up to [`TRIAGE_COUNT_CAP`]).
pub const TRIAGE_COUNT_BONUS: f32 = 0.1;
/// See [`TRIAGE_COUNT_BONUS`].
pub const TRIAGE_COUNT_CAP: f32 = 10.0;
/// Triage score per unit of nested container weight.
pub const TRIAGE_NESTED_BONUS: f32 = 0.5;
/// The blind UAV escorts while its last triage lead is younger than this (or the survey is
/// done), seconds.
pub const ESCORT_AFTER_TRIAGE_S: f32 = 20.0;
/// The route guide is over the site within this, metres.
pub const GUIDE_OVER_SITE_M: f32 = 3.0;
/// The route guide hovers this long over the site before it plans, seconds.
pub const GUIDE_HOVER_S: f32 = 6.0;
/// The route guide plans anyway after this long, seconds.
pub const GUIDE_TIMEOUT_S: f32 = 60.0;
/// A [GUIDE] keeps every this many route cells as a waypoint.
pub const GUIDE_WAYPOINT_STRIDE: usize = 6;
/// A [GUIDE] carries at most this many waypoints.
pub const GUIDE_MAX_WAYPOINTS: usize = 16;

// --- Motion --------------------------------------------------------------------------------

/// A waypoint (guide, breadcrumb) within this is passed, metres.
pub const WAYPOINT_PASSED_M: f32 = 1.0;
/// A goal nearer than this is driven to straight, without a route, metres.
pub const ROUTE_NEEDED_BEYOND_M: f32 = 1.0;
/// A route lookahead point lies this far along the path, metres.
pub const ROUTE_LOOKAHEAD_M: f32 = 3.0;
/// A UGV's route is kept while its goal moves less than this from the goal it was planned
/// for (a micro-orbit's point steps a metre or two a tick), metres; a blocked segment or a
/// farther move plans it again.
pub const ROUTE_KEEP_GOAL_SHIFT_M: f32 = 2.5;
/// After a route search fails, the same goal is searched again after this long, seconds.
pub const ROUTE_RETRY_S: f32 = 3.0;
/// A UGV whose route moves it less than this toward a goal farther than
/// [`PARKED_SHORT_GOAL_M`] is parked short of it, metres.
pub const PARKED_SHORT_STEP_M: f32 = 0.3;
/// See [`PARKED_SHORT_STEP_M`], metres.
pub const PARKED_SHORT_GOAL_M: f32 = 0.5;
/// A stalled UGV marks the cell this far ahead blocked, metres.
pub const STALL_AHEAD_M: f32 = 0.8;
/// A stalled UGV backs off this far, metres, ...
pub const UGV_BACKOFF_BACK_M: f32 = 2.0;
/// ... and this far to one side, metres, ...
pub const UGV_BACKOFF_SIDE_M: f32 = 2.5;
/// ... turning this far to that side, radians, ...
pub const UGV_BACKOFF_TURN_RAD: f32 = 1.2;
/// ... for this long, seconds.
pub const UGV_BACKOFF_S: f32 = 4.0;
/// The way back turns this fraction of [`UGV_BACKOFF_TURN_RAD`] to the side.
pub const UGV_BACKOFF_BACK_TURN_FRACTION: f32 = 0.4;
/// A stalled UAV backs off this far, metres, ...
pub const UAV_BACKOFF_M: f32 = 3.0;
/// ... for this long, seconds.
pub const UAV_BACKOFF_S: f32 = 2.0;
/// The UAV's climb over an obstacle it stalled against, per stall, metres.
pub const UAV_CLIMB_STEP_M: f32 = 4.0;
/// The canopy gauge reads depth returns higher than this above the ground as crowns,
/// metres.
pub const CANOPY_MIN_HEIGHT_M: f32 = 5.0;
/// ... within this planar distance of the UAV, metres.
pub const CANOPY_GAUGE_RADIUS_M: f32 = 30.0;
/// ... and takes this quantile of their heights as a frame's canopy top.
pub const CANOPY_TOP_QUANTILE: f32 = 0.9;
/// ... over this many frames (the median of their per-frame medians).
pub const CANOPY_GAUGE_FRAMES: usize = 10;
/// The law is re-derived when the measured canopy differs from its own by more than this,
/// metres.
pub const CANOPY_REMEASURE_M: f32 = 2.0;
/// The UAV never climbs above this height above ground, metres.
pub const UAV_MAX_ALTITUDE_M: f32 = 38.0;
/// After this long without a stall the UAV descends one climb step, seconds.
pub const UAV_DESCEND_AFTER_S: f32 = 10.0;

// --- Wedge escape ----------------------------------------------------------------------------

/// A UGV that has stayed within [`WEDGE_RADIUS_M`] for this long while bound elsewhere is
/// wedged, seconds: it retraces its breadcrumbs out (a rule beyond the paper's back-off).
pub const WEDGE_WINDOW_S: f32 = 45.0;
/// See [`WEDGE_WINDOW_S`], metres.
pub const WEDGE_RADIUS_M: f32 = 2.0;
/// The positions kept span the wedge window when the oldest is at most this younger than
/// it, seconds (ticks come a second apart).
pub const WEDGE_SPAN_SLACK_S: f32 = 0.5;
/// A UGV is bound elsewhere when its motion target is farther than this, metres.
pub const WEDGE_BOUND_ELSEWHERE_M: f32 = 3.0;
/// A wedge escape retraces the trail until this far from the wedge, metres.
pub const ESCAPE_DISTANCE_M: f32 = 6.0;
/// A wedge escape gives up after this long, seconds.
pub const ESCAPE_TIMEOUT_S: f32 = 30.0;
/// Breadcrumbs are dropped this far apart, metres.
pub const TRAIL_SPACING_M: f32 = 1.0;
/// Breadcrumbs kept.
pub const TRAIL_LEN: usize = 40;
/// A UGV whose wedge escape moved it less than this is trapped, metres.
pub const TRAPPED_MOVE_M: f32 = 1.0;
/// A trapped UGV stands still this long before it tries again, seconds.
pub const TRAPPED_WAIT_S: f32 = 60.0;

// --- The partner link ---------------------------------------------------------------------

/// A partner unheard this long is silent, seconds: two and a half heartbeat periods, so
/// one lost heartbeat (or two, with latency) is not yet silence.
pub const LINK_SILENT_AFTER_S: f32 = 2.5 * HEARTBEAT_PERIOD_S;
/// The UAV's relay leg toward a silent partner's last known position ends this close to
/// it, metres (planar: the UAV overhead).
pub const RELAY_REACHED_M: f32 = 8.0;

// --- Turn loop ---------------------------------------------------------------------------------

/// Planner turn period, simulated seconds.
pub const TURN_PERIOD_S: f32 = 5.0;

// --- The baselines' idle choosers ------------------------------------------------------------

/// Frontier detection reads the observed grid in square blocks this wide, metres: a lite
/// depth image's 12 x 9 samples land 3-5 m apart on the ground under a UAV at 25-30 m, so
/// the observed cells are a speckle that 4 m blocks join into one explored region.
pub const FRONTIER_BLOCK_M: f32 = 4.0;
/// An unexplored block with at least this many explored of its eight neighbours counts as
/// explored: a hole between depth samples is not a frontier (a convex region's outer rim
/// has at most five explored neighbours, so no true rim block is filled).
pub const FRONTIER_HOLE_FILL_NEIGHBOURS: usize = 6;
/// Frontier clusters smaller than this many blocks are dropped (Yamauchi's minimum
/// frontier size: a speck of unexplored ground is not worth a trip).
pub const FRONTIER_MIN_CLUSTER_BLOCKS: usize = 2;
/// A frontier's information gain counts the unexplored ground within the robot's sensing
/// radius of it, but no farther than this, metres (the UAV's d(a) reaches across a
/// standard disk, where every frontier would gain the same).
pub const FRONTIER_GAIN_RADIUS_MAX_M: f32 = 30.0;
/// Weight of the information gain (the unexplored share of the gain disk, 0-1), unitless.
pub const FRONTIER_GAIN_WEIGHT: f32 = 1.0;
/// Travel cost lambda, per metre: a frontier 100 m farther must promise a whole gain disk
/// more unexplored ground.
pub const FRONTIER_TRAVEL_COST_PER_M: f32 = 0.01;
/// The teammate-claim penalty at the partner's claimed frontier, fading to nothing at
/// [`FRONTIER_CLAIM_RADIUS_M`], unitless: half a gain disk, so the robots split up unless
/// the claimed region is much the better.
pub const FRONTIER_CLAIM_PENALTY: f32 = 0.5;
/// See [`FRONTIER_CLAIM_PENALTY`], metres: a UGV's sensing diameter.
pub const FRONTIER_CLAIM_RADIUS_M: f32 = 20.0;
/// A partner's [CLAIM] is heeded this long after it was heard, seconds (a claim is sent
/// each time the partner picks a new frontier).
pub const FRONTIER_CLAIM_TTL_S: f32 = 60.0;
/// A frontier goal is chosen again after this long even while it is still a frontier,
/// seconds: what the robot saw on the way may have opened a better one.
pub const FRONTIER_REPLAN_S: f32 = 10.0;
/// Frontiers within this of a frontier goal given up (never neared, parked short, or
/// reached while it stayed a frontier) are not chosen again, metres.
pub const FRONTIER_GIVEN_UP_M: f32 = 6.0;
/// VLFM's value map: goal-class detection mass (the posterior lifted above the prior by
/// goal rays, summed over the cells) and context objects count within this of a frontier,
/// metres.
pub const VLFM_VALUE_RADIUS_M: f32 = 12.0;
/// Detection mass at which the value map's detection term saturates (about ten cells at
/// the ridge cap), cells.
pub const VLFM_MASS_FULL: f32 = 3.0;
/// Weight of the saturated detection term, unitless: twice a gain disk, so goal evidence
/// outranks unexplored ground.
pub const VLFM_DETECTION_WEIGHT: f32 = 2.0;
/// Weight of the affinity term (the best affine context object near the frontier, its
/// affinity 0-1 fading with distance), unitless; see [`VLFM_DETECTION_WEIGHT`].
pub const VLFM_AFFINITY_WEIGHT: f32 = 2.0;
/// SemGraph-LLM's UAV broadcasts new graph nodes every this long, seconds.
pub const GRAPH_PERIOD_S: f32 = 4.0;
/// ... at most this many to a [GRAPH] message.
pub const GRAPH_NODES_PER_MESSAGE: usize = 4;
/// ... context objects the detector reported at least this often (one box is often a
/// phantom).
pub const GRAPH_MIN_SIGHTINGS: u32 = 2;
/// A graph node within this of one already in the graph, with the same label, is the same
/// node, metres (the context tracker's own merge distance).
pub const GRAPH_SAME_NODE_M: f32 = 5.0;
/// The UGV has visited a graph node once within this of it, metres (the route ends 4.5 m
/// short of a goal inside a structure; the parked-short rule skips the rest).
pub const GRAPH_NODE_VISITED_M: f32 = 4.0;
