//! What every panel is handed each frame: the console's state, read-only, and a sink for
//! the commands the operator gives (in the spirit of rerun's `ViewerContext` and its
//! command sender). A panel never reaches into the simulation or the shell: it reads
//! [`PanelCtx::state`] and calls [`PanelCtx::send`]; the shell carries the commands out
//! after the panels have drawn, in the order they were sent.

use std::cell::RefCell;

use crate::sim::SimCommand;
use crate::state::ConsoleState;

/// A command a panel gives: to the simulation, or to the console shell itself.
#[derive(Clone, Debug, PartialEq)]
pub enum UiCommand {
    /// For the simulation thread.
    Sim(SimCommand),
    /// Write the event log next to the console ("Save log").
    SaveLog,
    /// Open the new-mission dialog.
    OpenNewMission,
}

impl From<SimCommand> for UiCommand {
    fn from(command: SimCommand) -> Self {
        UiCommand::Sim(command)
    }
}

/// Collects the commands given during one frame, in order.
#[derive(Debug, Default)]
pub struct CommandSink {
    commands: RefCell<Vec<UiCommand>>,
}

impl CommandSink {
    /// Adds a command.
    pub fn send(&self, command: impl Into<UiCommand>) {
        self.commands.borrow_mut().push(command.into());
    }

    /// Takes every command given so far, oldest first.
    pub fn take(&self) -> Vec<UiCommand> {
        std::mem::take(&mut *self.commands.borrow_mut())
    }
}

/// A panel's view of the console for one frame.
pub struct PanelCtx<'a> {
    /// The mirrored state the snapshots fold into.
    pub state: &'a ConsoleState,
    /// UI frames per second lately.
    pub ui_fps: f32,
    sink: &'a CommandSink,
}

impl<'a> PanelCtx<'a> {
    /// A context over `state` whose commands go to `sink`.
    pub fn new(state: &'a ConsoleState, ui_fps: f32, sink: &'a CommandSink) -> Self {
        Self {
            state,
            ui_fps,
            sink,
        }
    }

    /// Gives a command (carried out after the panels have drawn).
    pub fn send(&self, command: impl Into<UiCommand>) {
        self.sink.send(command);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_come_out_in_the_order_they_were_sent() {
        let state = ConsoleState::default();
        let sink = CommandSink::default();
        let ctx = PanelCtx::new(&state, 60.0, &sink);
        ctx.send(SimCommand::Pause);
        ctx.send(UiCommand::SaveLog);
        ctx.send(SimCommand::Step(1.0));
        assert_eq!(
            sink.take(),
            [
                UiCommand::Sim(SimCommand::Pause),
                UiCommand::SaveLog,
                UiCommand::Sim(SimCommand::Step(1.0)),
            ]
        );
        assert!(sink.take().is_empty());
    }
}
