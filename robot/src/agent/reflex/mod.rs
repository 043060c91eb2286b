//! The 1 Hz reflex's modes (paper, Sec. "Control Loop Architecture"): [`Mode::Sweep`]
//! (take the next lead, else the idle sweep), [`Mode::Investigate`] (the lead investigation
//! and its arrival [`gate`]) and [`Mode::Hold`] (the committed hold and its [`veto`]es).
//! Each tick the current mode makes one [`Step`]: the next mode and where it wants to go.

pub mod gate;
pub(crate) mod hold;
pub(crate) mod investigate;
pub(crate) mod sweep;
pub mod sweep_points;
pub mod veto;

use glam::Vec2;

use self::hold::Hold;
use self::investigate::{HelpLog, Investigation};
use self::sweep::{SweepInputs, Sweeper};
use super::io::Said;
use super::leads::LeadQueue;
use super::me::Me;
use super::motion::ReflexState;
use super::tuning::INSPECTED_RADIUS_M;
use super::AgentEvent;
use crate::belief::Belief;
use crate::perception::Verdict;
use crate::scale_law::ScaleLaw;

/// The reflex's mode.
#[derive(Clone, Debug)]
pub(crate) enum Mode {
    /// No lead: the idle sweep.
    Sweep,
    /// A lead under investigation.
    Investigate(Investigation),
    /// A committed hold.
    Hold(Hold),
}

/// One tick's result of a reflex mode: the next mode and what it asks of the tick.
#[derive(Debug)]
pub(crate) struct Step {
    /// The next mode.
    pub mode: Mode,
    /// Where it wants to go, and whether a lead was given up.
    pub intent: Intent,
}

impl Step {
    /// `mode`, making for `target_m`.
    pub fn to(mode: Mode, target_m: Vec2) -> Self {
        Self {
            mode,
            intent: Intent {
                target_m: Some(target_m),
                gave_up: false,
                face_m: None,
            },
        }
    }

    /// `mode`, making for `target_m` and facing `face_m` once there.
    pub fn to_facing(mode: Mode, target_m: Vec2, face_m: Vec2) -> Self {
        let mut step = Self::to(mode, target_m);
        step.intent.face_m = Some(face_m);
        step
    }

    /// `mode`, staying put this tick.
    pub fn stay(mode: Mode) -> Self {
        Self {
            mode,
            intent: Intent {
                target_m: None,
                gave_up: false,
                face_m: None,
            },
        }
    }

    /// A lead given up: back to the sweep, staying put this tick.
    pub fn abandoned() -> Self {
        Self {
            mode: Mode::Sweep,
            intent: Intent {
                target_m: None,
                gave_up: true,
                face_m: None,
            },
        }
    }
}

/// What the reflex asks of the rest of the tick.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Intent {
    /// Where the reflex wants to go, world x and y; `None` stays put.
    pub target_m: Option<Vec2>,
    /// A lead was given up: the [GUIDE] advice for it is dropped.
    pub gave_up: bool,
    /// A point to face once at the target (the site a close look is of), world x and y.
    pub face_m: Option<Vec2>,
}

/// What the reflex's modes read and write at a tick, besides their own state and the law.
pub(crate) struct ReflexCtx<'a> {
    /// The robot at this tick.
    pub me: Me<'a>,
    /// The partner's last [POSITION].
    pub partner_m: Option<Vec2>,
    /// The UGV's last route ended short of its goal.
    pub parked_short: bool,
    /// The verifier's answer to the last request, and the point it was asked about.
    pub answer: Option<(Verdict, Vec2)>,
    /// The robot's belief.
    pub belief: &'a mut Belief,
    /// Its lead queue.
    pub leads: &'a mut LeadQueue,
    /// The tick's messages and events.
    pub said: &'a mut Said,
}

impl ReflexCtx<'_> {
    /// The verifier's answer to the last request if it was about `site_m` (asked within
    /// [`INSPECTED_RADIUS_M`] of it): an answer about another lead's site, asked before
    /// that lead ended, is not about this one.
    pub fn verdict_about(&self, site_m: Vec2) -> Option<Verdict> {
        self.answer
            .filter(|(_, asked)| asked.distance(site_m) <= INSPECTED_RADIUS_M)
            .map(|(v, _)| v)
    }
}

/// What the idle sweep is handed besides the context.
pub(crate) struct Idle<'a> {
    /// The sweep's state.
    pub sweeper: &'a mut Sweeper,
    /// The cue prior's weights.
    pub cue_prior: &'a [(String, f32)],
    /// The escort point, while the blind UAV escorts.
    pub escort_m: Option<Vec2>,
    /// The operator's redirect target, while one is in force.
    pub redirect: &'a mut Option<Vec2>,
}

/// The reflex: its mode and the [HELP]s asked so far.
#[derive(Debug)]
pub(crate) struct Reflex {
    /// The current mode.
    pub mode: Mode,
    help: HelpLog,
}

impl Default for Reflex {
    fn default() -> Self {
        Self {
            mode: Mode::Sweep,
            help: HelpLog::default(),
        }
    }
}

impl Reflex {
    /// Whether the reflex holds a motion target of its own (a lead or a hold): the planner
    /// is locked out and the blind UAV's roles wait.
    pub fn busy(&self) -> bool {
        !matches!(self.mode, Mode::Sweep)
    }

    /// A one-word description of the mode.
    pub fn state_name(&self) -> &'static str {
        match self.mode {
            Mode::Sweep => "sweep",
            Mode::Investigate(_) => "investigate",
            Mode::Hold(_) => "hold",
        }
    }

    /// What the pilot needs to know of the mode.
    pub fn state(&self) -> ReflexState {
        ReflexState {
            investigating: matches!(self.mode, Mode::Investigate(_)),
            holding: matches!(self.mode, Mode::Hold(_)),
        }
    }

    /// The partner found nothing at `site_m` ([NOT FOUND]): an investigation or a hold of
    /// that site (within [`INSPECTED_RADIUS_M`] of it) ends (the site is blacklisted for
    /// both robots). Returns whether one ended. (Keeping a hold this robot's own verifier
    /// had confirmed cost successes on seeds 0-59: 46 to 41 standard, 56 to 50 forest.)
    pub fn cancel_at(&mut self, site_m: Vec2) -> bool {
        let near = |p: Vec2| p.distance(site_m) <= INSPECTED_RADIUS_M;
        let ends = match &self.mode {
            Mode::Investigate(i) => near(i.site_m),
            Mode::Hold(h) => near(h.site_m),
            Mode::Sweep => false,
        };
        if ends {
            self.mode = Mode::Sweep;
        }
        ends
    }

    /// A partner's [CONVERGE] pre-empts a lead investigation of our own (paper, Sec.
    /// "Ground Search Policy"): the investigation ends and the sweep takes the converge.
    pub fn preempt_for_converge(&mut self) {
        if let Mode::Investigate(i) = &self.mode {
            if !i.is_converge() {
                self.mode = Mode::Sweep;
            }
        }
    }

    /// An urgent operator message pre-empts the reflex's motion target: an investigation
    /// or a hold ends (nothing is blacklisted) and the sweep takes the operator's
    /// redirect. Returns the state it ended, if any.
    pub fn preempt_for_operator(&mut self) -> Option<&'static str> {
        let ended = self.busy().then(|| self.state_name());
        self.mode = Mode::Sweep;
        ended
    }

    /// One tick: the current mode steps and the reflex moves to the next one.
    pub fn step(&mut self, cx: &mut ReflexCtx<'_>, law: &mut ScaleLaw, idle: Idle<'_>) -> Intent {
        let mode = std::mem::replace(&mut self.mode, Mode::Sweep);
        let step = match mode {
            Mode::Hold(h) => h.step(cx, law),
            Mode::Investigate(i) => i.step(cx, law, &mut self.help),
            Mode::Sweep => self.sweep(cx, law, idle),
        };
        self.mode = step.mode;
        step.intent
    }

    /// The sweep: the next lead if there is one (investigated at once), else the idle
    /// waypoint.
    fn sweep(&mut self, cx: &mut ReflexCtx<'_>, law: &mut ScaleLaw, idle: Idle<'_>) -> Step {
        if let Some(lead) = cx.leads.next(&cx.me, law, cx.belief, *idle.redirect) {
            cx.said.event(AgentEvent::LeadTaken {
                site_m: lead.site_m,
                source: lead.source.name().into(),
            });
            return Investigation::new(lead, &cx.me).step(cx, law, &mut self.help);
        }
        let inputs = SweepInputs {
            belief: cx.belief,
            cue_prior: idle.cue_prior,
            escort_m: idle.escort_m,
            parked_short: cx.parked_short,
            partner_m: cx.partner_m,
        };
        let target = idle
            .sweeper
            .idle_target(&cx.me, &inputs, law, idle.redirect, cx.said);
        Step::to(Mode::Sweep, target)
    }
}
